"""Policy-free ILC agents: ``reset(reference, dt) -> command``, ``update(error) -> command``."""
