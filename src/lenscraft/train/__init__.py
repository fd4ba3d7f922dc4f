"""Training of the LensCraft network with Lightning: ``fit`` (train/fit.py), the module
(train/module.py), data preparation (train/data.py) and the settings (train/config.py)."""
