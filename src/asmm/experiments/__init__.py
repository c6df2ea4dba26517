"""Experiments: the protocol of paper section 6.3, its figures and its report; adaptation to a changed body."""

from .adapt import adapt
from .adaptation import ADAPT_QUICK, AdaptSettings, run_adaptation
from .protocol import QUICK, ProtocolResult, ReproduceSettings, run_protocol
from .reproduce import reproduce
from .tasks import draw_trials

__all__ = ["QUICK", "ProtocolResult", "ReproduceSettings", "draw_trials", "run_protocol", "reproduce",
           "ADAPT_QUICK", "AdaptSettings", "run_adaptation", "adapt"]
