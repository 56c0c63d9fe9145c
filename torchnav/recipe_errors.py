"""``recipe_main``: a hydra main whose user errors read as one line, with exit status 2.

A recipe's mistakes (a bad field, a missing file, a checkpoint of another network) raise
``ValueError`` or ``FileNotFoundError`` with a message that names the field and its
allowed values; hydra's own (an unknown group option ``policy=nope``, an unknown key
without ``+`` ``eval.nope=1``, an override it cannot parse ``eval.num_envs=[1,2``) raise
one of its compact errors, which it prints over several lines with exit status 1. Under
:func:`recipe_main` both print ``error: <one line>`` on stderr and exit with status 2
(the usual status of a command-line mistake): the override and, for a group, its
options. The trace stays there for bugs: any other exception goes through with its
stack trace (status 1), and ``debug=true`` on the command line (taken out before hydra
reads it) or ``HYDRA_FULL_ERROR=1`` lets every error through with its full trace.

Examples:
    A recipe writes, instead of ``@hydra.main(...)``::

        @recipe_main(config_path="../conf/evaluate", config_name="evaluate")
        def main(cfg: DictConfig) -> None:
            print(evaluate(cfg).report)

    >>> @recipe_main(config_path=None, config_name=None)
    ... def main(cfg): raise ValueError("eval.num_envs=-1 must be an int >= 1")
    >>> main.__name__
    'main'
    >>> from hydra.errors import MissingConfigException
    >>> one_line(MissingConfigException("In 'evaluate': Could not find 'policy/rll'",
    ...                                 "policy/rll", ["corner", "frontier", "rl"]))
    "policy='rll'; allowed: ['corner', 'frontier', 'rl']; did you mean 'rl'?"
"""

from __future__ import annotations

import difflib
import functools
import os
import sys
from collections.abc import Callable

import hydra
from hydra.errors import CompactHydraException, MissingConfigException, OverrideParseException
from omegaconf import DictConfig

USER_ERRORS = (ValueError, FileNotFoundError)  # what a recipe raises for a user's mistake
HYDRA_ERRORS = (CompactHydraException,)  # what hydra prints without a trace: a bad override
DEBUG = ("debug=true", "debug=false")  # the switch, taken out of the command line
FULL_ERROR = "HYDRA_FULL_ERROR"  # "1": hydra re-raises what it would print
USAGE_STATUS = 2


def one_line(e: BaseException) -> str:
    """Return a hydra error as one line: the group option with the allowed ones, or the
    override and hydra's message (its config search path left out)."""
    if isinstance(e, MissingConfigException) and e.options and e.missing_cfg_file:
        group, _, option = e.missing_cfg_file.rpartition("/")
        options = list(e.options)
        near = difflib.get_close_matches(option, options, n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        return f"{group}={option!r}; allowed: {options}{hint}"
    lines = [x.strip().rstrip(".") for x in str(e).split("\nConfig search path:")[0]
             .splitlines()]
    if e.__cause__ is not None:  # omegaconf's reason; its full_key / object_type lines left
        lines.append(str(e.__cause__).strip().splitlines()[0])
    text = "; ".join(dict.fromkeys(x for x in lines if x))
    if isinstance(e, OverrideParseException) and e.override not in text:
        return f"{e.override}: {text}"
    return text


def _usage_error(message: str) -> None:
    print(f"error: {message}", file=sys.stderr)
    sys.exit(USAGE_STATUS)


def recipe_main(config_path: str | None, config_name: str | None
                ) -> Callable[[Callable[[DictConfig], None]], Callable[[], None]]:
    """Return a decorator that makes ``fn(cfg)`` a hydra main (``config_path`` relative
    to the recipe's file, as for ``hydra.main``) printing user errors as one line."""

    def decorate(fn: Callable[[DictConfig], None]) -> Callable[[], None]:
        traced = [False]  # debug=true or HYDRA_FULL_ERROR=1 on this run's command line

        @functools.wraps(fn)  # hydra finds config_path from the wrapped recipe function
        def task(cfg: DictConfig) -> None:
            try:
                fn(cfg)
            except USER_ERRORS as e:  # caught here, so that a sweep stops at its first
                if traced[0]:
                    raise
                _usage_error(str(e))

        run = hydra.main(config_path=config_path, config_name=config_name,
                         version_base=None)(task)

        @functools.wraps(fn)
        def main() -> None:
            traced[0] = ("debug=true" in sys.argv[1:]
                         or os.environ.get(FULL_ERROR) == "1")
            sys.argv[1:] = [a for a in sys.argv[1:] if a not in DEBUG]
            before = os.environ.get(FULL_ERROR)
            os.environ[FULL_ERROR] = "1"  # hydra raises its errors here instead of printing
            try:
                run()
            except (*HYDRA_ERRORS, *USER_ERRORS) as e:
                if traced[0]:
                    raise
                _usage_error(one_line(e) if isinstance(e, HYDRA_ERRORS) else str(e))
            finally:
                if before is None:
                    del os.environ[FULL_ERROR]
                else:
                    os.environ[FULL_ERROR] = before

        return main

    return decorate
