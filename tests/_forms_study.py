"""A small study folder for the tablet-page tests: the terminal tests' protocol (two blocks,
two questionnaires of two items each, one with a does-not-fit option)."""
from test_session_terminal import make_study

__all__ = ["make_study"]
