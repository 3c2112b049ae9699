"""The Hydra configs of the apps (p2a.conf in the wheel): a package so that the apps find
them as ``pkg://p2a.conf`` when run as console scripts."""
