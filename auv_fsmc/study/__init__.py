"""The paper's study (SMC vs FSMC) and robustness campaigns."""
