# The paper's kernel: ARD RBF, ℓ = 1, σf² = 1, σn² = 0.01, all fixed.
kernel: rbf
lengthscale: 1.0
outputscale: 1.0
noise: 0.01
train: false
