# ARD RBF started at the paper's values, hyperparameters fitted by exact marginal likelihood.
kernel: rbf
lengthscale: 1.0
outputscale: 1.0
noise: 0.01
train: true
