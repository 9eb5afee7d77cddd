"""The figures people want to look at; every function returns a matplotlib ``Figure``."""
