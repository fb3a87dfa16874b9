"""Physical constants the library shares, so that each has one value."""

GRAVITY = 9.80665
"""m s^-2: standard gravity (CGPM 1901), both the weight of a vehicle's masses and the unit
``g`` of a measured accelerometer channel. With it the H20-44 half car's static axle loads
are 35.6 kN and 142.3 kN."""
