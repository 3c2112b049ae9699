# The drawing GUI (python -m experiments.draw). Keys: docs/gui.md, or h in the window.
#   python -m experiments.draw session=p2a_session.pt demos=[alpha,s] model=geogp_paper
defaults:
  - model: geogp          # conf/model/*: any GeoGP entry (geogp, geogp_paper)
  - _self_

# Strokes are resampled by arc length (pen speed), so a prompt's sample count carries no tempo:
# the GUI aligns without the default preset's tempo prior (p2a.alignment.procrustes.ProcrustesAlignment).
alignment: {name: procrustes, pace_range: null, pace_weight: 0.0}

backend: null             # matplotlib backend: TkAgg, QtAgg, ...; null = matplotlib's choice
session: null             # session file to load at start
demos: []                 # bundled demos to teach at start (p2a.datasets.demos.demo_names())
overlays: []              # switched on at start: baseline, replay, alignment
prompt:                   # a scripted prompt from a bundled demo (demo: null = none)
  demo: null
  fraction: 0.4           # the first 40 % of its samples
  scale: 0.8
  angle_deg: 30.0
  shift: [0.01, -0.01]    # metres
screenshot: null          # save the figure to this PNG after start-up (headless: then exit)
dpi: 80

gui:                      # p2a.gui.GuiConfig
  board_size: 0.2         # m, square, centred at the origin
  pen_speed: 0.04         # m/s: strokes are resampled to pen_speed * dt spacing
  dt: 0.05                # s: 20 Hz input rate
  relative_speed: false   # true: prompt resampled at pen_speed x its scale found (docs/gui.md)
  live_rate: 20.0         # Hz: most live prediction updates while drawing a prompt
  live_max_steps: 80      # rollout guard while drawing
  max_steps: null         # rollout guard after the pen is lifted (null: the model's)
  min_prompt: 4           # fewest prompt samples (raised to the model's own minimum)
  min_demo: 15            # fewest demo samples
  baseline_window: 10     # window of the Cartesian GP baseline (b)
  session: p2a_session.pt # s / l
  export: p2a_drawing.png # e
  figsize: [11.0, 7.0]
  colours:
    demo: "#1f77b4"
    skills: ["#4c72b0", "#55a868", "#8172b2", "#ccb974", "#64b5cd", "#dd8452"]
    prompt: "#222222"
    completion: "#c44e52"
    band: "#c44e52"
    stop: "#c44e52"
    baseline: "#2ca02c"
    replay: "#9467bd"
    alignment: "#ff7f0e"
    background: "#fbfbf7"
