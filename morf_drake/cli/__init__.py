"""The ``morf-drake`` command line (:func:`main`); subcommands in :mod:`morf_drake.cli.main`.

Importing the command line loads pydrake, which takes a second or more. A
Ctrl-C or SIGTERM in that time would end the process with a traceback (or
pydrake's "ImportError: initialization failed"); instead the signal is
noted, and once the imports are done the process exits with one line and
the signal's status (130, 143): nothing has been written yet.
"""

import signal
import sys
import threading

_noted: list[int] = []
_previous: dict = {}
if threading.current_thread() is threading.main_thread():
    for _s in (signal.SIGINT, signal.SIGTERM):
        _previous[_s] = signal.signal(_s, lambda signum, _frame: _noted.append(signum))
try:
    from morf_drake.cli.main import main
finally:
    for _s, _h in _previous.items():
        signal.signal(_s, _h)
if _noted:
    _name = "terminated (SIGTERM)" if _noted[0] == signal.SIGTERM else "interrupted"
    print(f"morf-drake: {_name} while starting; no outputs written", file=sys.stderr)
    sys.exit(128 + _noted[0])

__all__ = ["main"]
