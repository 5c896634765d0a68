"""``python -m regrasp``: the ``regrasp`` command (:mod:`regrasp.command`)."""

from regrasp.command import main

main()
