"""Demonstrations and shape corpora: bundled demos, LASA, the planar, spatial and compound corpora,
drawings of several strokes (files, words with pen lifts).

>>> from p2a.datasets import demo_names, get_shape
>>> "treble_clef" in demo_names(), get_shape("circle").points.shape[1]
(True, 2)
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'COMPOUND_KINDS': 'p2a.datasets.compound_corpus',
    'compound_corpus': 'p2a.datasets.compound_corpus',
    'compound_names': 'p2a.datasets.compound_corpus',
    'get_compound': 'p2a.datasets.compound_corpus',
    'word_outline': 'p2a.datasets.compound_corpus',
    'word_drawing': 'p2a.datasets.compound_corpus',
    'PEN_LIFT_WORDS': 'p2a.datasets.compound_corpus',
    'load_drawing': 'p2a.datasets.drawings',
    'save_drawing': 'p2a.datasets.drawings',
    'KINDS': 'p2a.datasets.corpus',
    'HALVES': 'p2a.datasets.corpus',
    'CorpusShape': 'p2a.datasets.corpus',
    'corpus': 'p2a.datasets.corpus',
    'corpus_names': 'p2a.datasets.corpus',
    'get_shape': 'p2a.datasets.corpus',
    'plot_corpus': 'p2a.datasets.corpus',
    'DEFAULT_DT': 'p2a.datasets.demos',
    'DEMO_DIR': 'p2a.datasets.demos',
    'BOARD_SIZE': 'p2a.datasets.demos',
    'load_trajectory': 'p2a.datasets.demos',
    'save_trajectory': 'p2a.datasets.demos',
    'resample': 'p2a.datasets.demos',
    'load_demo': 'p2a.datasets.demos',
    'demo_names': 'p2a.datasets.demos',
    'shape_names': 'p2a.datasets.lasa',
    'split_halves': 'p2a.datasets.lasa',
    'half_of': 'p2a.datasets.lasa',
    'resolve_shapes': 'p2a.datasets.lasa',
    'shard': 'p2a.datasets.lasa',
    'resample_time': 'p2a.datasets.lasa',
    'resample_arclength': 'p2a.datasets.lasa',
    'prepare': 'p2a.datasets.lasa',
    'surface_of': 'p2a.datasets.lasa',
    'load_shape': 'p2a.datasets.lasa',
    'same_motion': 'p2a.datasets.lasa',
    'SPACE_KINDS': 'p2a.datasets.space_corpus',
    'SURFACES': 'p2a.datasets.space_corpus',
    'space_corpus': 'p2a.datasets.space_corpus',
    'space_corpus_names': 'p2a.datasets.space_corpus',
    'get_space_shape': 'p2a.datasets.space_corpus',
    'onto_surface': 'p2a.datasets.space_corpus',
    'plot_space_corpus': 'p2a.datasets.space_corpus',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
