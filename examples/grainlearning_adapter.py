"""dempc as the simulator of a GrainLearning Bayesian calibration (no GrainLearning needed here).

GrainLearning's DynamicSystem calls `callback(system, **kwargs)` with `system.param_data`
(num_samples x num_params, columns named by `system.param_names`) and expects
`system.set_sim_data(data)`, one (num_obs x num_steps) array per sample. dempc's results are
static moduli, so each sample has one "step". Usage with GrainLearning installed:

    from grainlearning import BayesianCalibration
    from grainlearning_adapter import dempc_callback
    calibration = BayesianCalibration.from_dict({
        "system": {"param_names": ["E_star", "K_star"], "param_min": [5e10, 2.0],
                   "param_max": [2e11, 10.0], "obs_names": ["E", "nu"], "ctrl_name": "step",
                   "ctrl_data": [0.0], "obs_data": [[78e9], [0.206]], "num_samples": 20,
                   "callback": dempc_callback(packing=2000)},
        ...})

Run this file to see the adapter fill a stand-in system:
    PYTHONPATH=build/python python3 examples/grainlearning_adapter.py --particles 2000
"""
import argparse

import numpy as np

import dempc


def dempc_callback(packing=None, fixed=None, **evaluate_options):
    """A GrainLearning callback evaluating every sample with dempc.evaluate in one parallel call.

    packing: as dempc.evaluate (a Packing, a file or a sphere count); fixed: parameters held
    for every sample, e.g. {"gap_ratio": 0.5}; evaluate_options: cache, jobs, load_cases, ...
    The observables are `system.obs_names`, each one of dempc.evaluate's outputs (E [Pa],
    nu [-], G [Pa], coordination [-], ...).
    """
    fixed = dict(fixed or {})

    def run_sim(system, **kwargs):
        params = np.asarray(system.param_data, dtype=np.float64)
        names = list(system.param_names)
        if fixed:
            held = np.tile([fixed[name] for name in fixed], (params.shape[0], 1))
            params = np.hstack([params, held])
            names += list(fixed)
        outputs = list(system.obs_names)
        values = dempc.evaluate(params, names=names, packing=packing, outputs=outputs,
                                **evaluate_options)
        system.set_sim_data([row.reshape(len(outputs), 1) for row in values])

    return run_sim


class StandInSystem:
    """The attributes of GrainLearning's DynamicSystem that a callback uses."""

    def __init__(self, param_names, param_data, obs_names):
        self.param_names = param_names
        self.param_data = np.asarray(param_data)
        self.obs_names = obs_names
        self.num_samples = len(self.param_data)
        self.sim_data = None

    def set_sim_data(self, data):
        self.sim_data = np.array(data)  # num_samples x num_obs x num_steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=2000)
    parser.add_argument("--cache", default="", help="run-cache file (default: dempc's own)")
    args = parser.parse_args()
    rng = np.random.default_rng(7)
    samples = np.column_stack([rng.uniform(5e10, 2e11, 8), rng.uniform(2.0, 10.0, 8)])
    system = StandInSystem(["E_star", "K_star"], samples, ["E", "nu"])
    dempc_callback(packing=args.particles, cache=args.cache or True)(system, curr_iter=0)
    for params, sim in zip(system.param_data, system.sim_data):
        print("E* = %6.1f GPa, K* = %5.2f -> E = %6.2f GPa, nu = %.4f" % (
            params[0] / 1e9, params[1], sim[0, 0] / 1e9, sim[1, 0]))


if __name__ == "__main__":
    main()
