"""The learning core: stable dynamical systems from demonstrations (GMM/EM + GMR + Table III).

from shared.ds import Demonstration, FitOptions, fit, load_model
model = fit([Demonstration(t, x) for t, x in demos])
model.velocity(x); model.rollout(start, dt=0.01, steps=500); model.save("model.json")
"""

from shared.ds.demos import DemoError, Demonstration, load_demos, save_demos
from shared.ds.model import ModelFileError, StableDS, fit, load_model, loads_model
from shared.ds.options import FitOptions, OptionsError, RegionOptions
from shared.ds.report import TrainingReport

__all__ = [
    "Demonstration",
    "DemoError",
    "FitOptions",
    "ModelFileError",
    "OptionsError",
    "RegionOptions",
    "StableDS",
    "TrainingReport",
    "fit",
    "load_demos",
    "load_model",
    "loads_model",
    "save_demos",
]
