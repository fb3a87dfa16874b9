"""vbishm-modal: the bridge's first natural frequencies, a feature family for vbishm."""
