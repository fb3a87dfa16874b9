"""The ARIMA family's detection: its location rules and the weather taken out of its distances."""
