"""waa: a visual action workspace in which vision-language models pilot a robot arm."""

from waa._runtime import configure_runtime

configure_runtime()

__version__ = "0.1.0"
