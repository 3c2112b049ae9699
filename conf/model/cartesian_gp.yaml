# The paper's "exact GP": a window of w absolute positions -> the next absolute position,
# the paper's hyperparameters (p2a.predictors.cartesian_gp.CartesianGP's defaults). It has no
# transform, so it is asked for exactly len(reference) - len(prompt) steps (horizon: demo; every
# prepared LASA demo has the same number of samples, so this equals the true continuation's
# length). A chosen kernel group overrides its GP settings (null fields are dropped).
_target_: p2a.bench.method.Method
_recursive_: false
name: cartesian_gp
label: CartesianGP (exact GP)
horizon: demo
model:
  _target_: p2a.CartesianGP
  kernel: ${oc.select:kernel.kernel,null}
  lengthscale: ${oc.select:kernel.lengthscale,null}
  outputscale: ${oc.select:kernel.outputscale,null}
  noise: ${oc.select:kernel.noise,null}
  train: ${oc.select:kernel.train,null}
