"""Object conversion: YCB / MSO / any mesh into a MuJoCo object library (CoACD collision)."""
