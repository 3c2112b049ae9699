# ARD Matérn-5/2, hyperparameters fitted by exact marginal likelihood.
kernel: matern52
lengthscale: 1.0
outputscale: 1.0
noise: 0.01
train: true
