"""cocotb verification environment of the stereo depth core."""
