# calibration
