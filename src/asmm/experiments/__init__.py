"""Experiments: the protocol of paper section 6.3, its figures and its report."""

from .protocol import QUICK, ProtocolResult, ReproduceSettings, draw_trials, run_protocol
from .reproduce import reproduce

__all__ = ["QUICK", "ProtocolResult", "ReproduceSettings", "draw_trials", "run_protocol", "reproduce"]
