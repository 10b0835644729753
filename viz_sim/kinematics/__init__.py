"""Kinematics: position on the WGS-84 ellipsoid, magnetic declination, and the lateral/vertical laws."""
