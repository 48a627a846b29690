"""The RobIAS console: session loop, recording, command line and Textual console."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("robias-console")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+source"
