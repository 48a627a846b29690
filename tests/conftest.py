"""pytest configuration for the test folder."""

# A script run by hand (coverage-guided fuzzing with the optional ``fuzz`` extra), not a test
# module: the doctest collector must not import it, since atheris is not a test dependency.
collect_ignore = ["atheris_fuzz.py"]
