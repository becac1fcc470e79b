# estimator: targets are added by its own work.
