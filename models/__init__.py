"""Bit-exact Python reference models of the stereo depth core."""
