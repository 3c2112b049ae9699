# The paper's "exact GP": a window of w absolute positions -> the next absolute position,
# the paper's hyperparameters. It has no transform, so it is asked for exactly
# len(reference) - len(prompt) steps (horizon: demo; every prepared LASA demo has the same
# number of samples, so this equals the true continuation's length).
_target_: p2a.bench.method.Method
_recursive_: false
name: cartesian_gp
label: CartesianGP (exact GP)
horizon: demo
model:
  _target_: p2a.CartesianGP
  window: 10
  kernel: ${oc.select:kernel.kernel,rbf}
  lengthscale: ${oc.select:kernel.lengthscale,1.0}
  outputscale: ${oc.select:kernel.outputscale,1.0}
  noise: ${oc.select:kernel.noise,0.01}
  train: ${oc.select:kernel.train,false}
