"""`make sim` and `make point`: the user commands, on top of the models and the verification library."""
