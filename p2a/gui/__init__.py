"""Drawing GUI: teach skills by drawing, prompt them, watch GeoGP complete them live.

``python -m experiments.draw`` starts it; see ``docs/gui.md`` for the keys.
"""

from p2a.gui.app import DrawingApp
from p2a.gui.config import GuiConfig
from p2a.gui.session import Session, load_session, save_session

__all__ = ["DrawingApp", "GuiConfig", "Session", "load_session", "save_session"]
