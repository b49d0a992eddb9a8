"""Dynamics in the paper's coordinates: CoM form of §4.1 (Prop. 2) and Euler-angle form of §3."""
