# The drawing GUI (python -m experiments.draw). Keys: docs/gui.md, or h in the window.
#   python -m experiments.draw session=p2a_session.pt demos=[alpha,s] model=geogp_paper
#   python -m experiments.draw gui.end_pause_s=1.5   # pen up this long ends a drawing of strokes
# Every setting and its default: experiments.draw.DrawApp, its gui node p2a.gui.config.GuiConfig.
defaults:
  - draw_schema
  - model: geogp          # conf/model/*: any GeoGP entry (geogp, geogp_paper)
  - _self_
