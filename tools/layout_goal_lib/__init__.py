"""The parts of tools/layout_goal.py: constants and OpenEXR files (common), the layouts' own
numpy formulas and supersampling (layouts), the irradiance metric and the runs of envlight
(metric), the formulas' self-check (selfcheck) and the timings (speed)."""
