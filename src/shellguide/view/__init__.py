"""3-D views in a local web page (viser): replay a result directory, or guide live.

``shellguide view RESULT_DIR`` and ``shellguide view --live ROBOT.yaml`` (docs/view.md).
The modules that need viser import it when used; this package imports nothing heavy.
"""

from shellguide.view.view_errors import ViewError

__all__ = ["ViewError"]
