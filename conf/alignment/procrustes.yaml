# Similarity of the best-matching demo prefix (2-D Umeyama; p2a.alignment.procrustes.ProcrustesAlignment).
name: procrustes
points: 64
min_length: 3
stride: 4
pace_range: null
