"""btcbr: plan home-service robot tasks by case-based reasoning, run them as behaviour trees."""

__version__ = "0.1.0"
