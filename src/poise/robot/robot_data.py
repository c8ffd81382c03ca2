"""Robot descriptions from the ``example-robot-data`` package (``pip install 'poise[robots]'``).

The wheel has no importable module, only data under ``cmeel.prefix``: its
``robots/<robot>`` folders (``g1_description``, ``talos_data``, …) are found
through its distribution metadata. A spec file names a model in it as
``model: example-robot-data:<robot>/<path>``.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from poise.errors import SpecError, install_hint

#: The distribution, and where its wheel puts the descriptions relative to its site-packages.
_ERD_DIST = "example-robot-data"
_ERD_SHARE = Path("cmeel.prefix") / "share" / "example-robot-data" / "robots"
INSTALL_HINT = install_hint("robots")


class RobotDataMissing(SpecError):
    """A robot description package that is not installed; the message says how to install it.

    A SpecError, so the command line reports it on one line like any other robot problem.
    """


def example_robot_data_dir(robot: str) -> Path:
    """The ``robots/<robot>`` folder of the installed ``example-robot-data`` wheel."""
    try:
        dist = importlib.metadata.distribution(_ERD_DIST)
    except importlib.metadata.PackageNotFoundError:
        raise RobotDataMissing(
            f"{robot} comes from the example-robot-data package, which is not installed; {INSTALL_HINT}"
        ) from None
    folder = Path(str(dist.locate_file(_ERD_SHARE / robot)))
    if not folder.is_dir():
        raise RobotDataMissing(f"example-robot-data {dist.version} has no {robot} (looked in {folder}); "
                               f"reinstall it; {INSTALL_HINT}")
    return folder
