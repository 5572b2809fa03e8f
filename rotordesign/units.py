"""Unit conversions used at the edges (CLI, YAML, reports): SI inside, rpm and Hz outside."""

from math import pi

RPM = 30.0 / pi  # rad/s → rpm: speed_rpm = speed_rad_s * RPM
HZ = 1.0 / (2.0 * pi)  # rad/s → Hz
