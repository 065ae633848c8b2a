"""Watching what evolved: replay pages and the front page of a results folder (issue 13).

* :mod:`cga.view.replay`: one self-contained HTML page (script, style and data
  inline) that replays one or several evaluations in simulated time.
* :mod:`cga.view.frontpage`: ``index.html`` at the root of a results folder: its
  tables, fitness plots and a link to each run's replay.

The replays of a folder made before are written from its records by
:mod:`cga.experiments.replays` (``cga view``).
"""

from cga.view.frontpage import front_page, write_front_page
from cga.view.replay import Replay, record_replay, replay_page, tracks_of_page

__all__ = ["Replay", "record_replay", "replay_page", "tracks_of_page", "front_page", "write_front_page"]
