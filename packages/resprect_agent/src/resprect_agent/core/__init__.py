"""The SAC core shared by every method: networks, buffer, update, checkpoint, evaluation, loop."""
