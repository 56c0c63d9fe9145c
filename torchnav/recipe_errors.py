"""``recipe_main``: a hydra main whose user errors read as one line, with exit status 2.

A recipe's mistakes (a bad field, a missing file, a checkpoint of another network) raise
``ValueError`` or ``FileNotFoundError`` with a message that names the field and its
allowed values. Under a plain ``hydra.main`` that message comes inside a stack trace;
:func:`recipe_main` prints ``error: <message>`` on stderr and exits with status 2 (the
usual status of a command-line mistake). The trace stays there for bugs: ``debug=true``
on the command line (taken out before hydra reads it) or ``HYDRA_FULL_ERROR=1`` lets the
error through to hydra, which then prints it in full.

Examples:
    A recipe writes, instead of ``@hydra.main(...)``::

        @recipe_main(config_path="../conf/evaluate", config_name="evaluate")
        def main(cfg: DictConfig) -> None:
            print(evaluate(cfg).report)

    >>> @recipe_main(config_path=None, config_name=None)
    ... def main(cfg): raise ValueError("eval.num_envs=-1 must be an int >= 1")
    >>> main.__name__
    'main'
"""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable

import hydra
from omegaconf import DictConfig

USER_ERRORS = (ValueError, FileNotFoundError)  # what a recipe raises for a user's mistake
DEBUG = ("debug=true", "debug=false")  # the switch, taken out of the command line
USAGE_STATUS = 2


def recipe_main(config_path: str | None, config_name: str | None
                ) -> Callable[[Callable[[DictConfig], None]], Callable[[], None]]:
    """Return a decorator that makes ``fn(cfg)`` a hydra main (``config_path`` relative
    to the recipe's file, as for ``hydra.main``) printing user errors as one line."""

    def decorate(fn: Callable[[DictConfig], None]) -> Callable[[], None]:
        @functools.wraps(fn)  # hydra finds config_path from the wrapped recipe function
        def task(cfg: DictConfig) -> None:
            try:
                fn(cfg)
            except USER_ERRORS as e:
                if os.environ.get("HYDRA_FULL_ERROR") == "1":
                    raise
                print(f"error: {e}", file=sys.stderr)
                sys.exit(USAGE_STATUS)

        run = hydra.main(config_path=config_path, config_name=config_name,
                         version_base=None)(task)

        @functools.wraps(fn)
        def main() -> None:
            if "debug=true" in sys.argv[1:]:
                os.environ["HYDRA_FULL_ERROR"] = "1"
            sys.argv[1:] = [a for a in sys.argv[1:] if a not in DEBUG]
            run()

        return main

    return decorate
