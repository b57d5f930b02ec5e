"""Pilots and agents: model backends, the main loop, sub-agents, the scripted expert."""
