# The paper's alignment: rotation from the start headings, scale λ from checkpoints
# (p2a.alignment.paper.PaperAlignment).
name: paper
checkpoints: 10
tolerance: 0.25
