# csi_frontend: targets are added by its own work.
