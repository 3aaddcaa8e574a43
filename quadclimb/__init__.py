"""quadclimb: learned quadruped obstacle negotiation on PyBullet (Lee, Shen, Yu, Singh, Ng)."""

__version__ = "0.1.0"
