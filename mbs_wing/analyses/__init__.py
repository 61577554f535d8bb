"""Analyses: one module per analysis type, each declaring its `ANALYSIS` (name, settings table,
run function; see base.AnalysisType). The explicit list below is the registry: adding an
analysis type is one new module here plus one line in `ANALYSES`."""
from . import (dynamic, flight_modes, flight_response, flutter, flutter_deformation, flutter_time_response, gust_response, lco_sweep, modes,
               prescribed_root_motion, static, static_polar, flutter_vs_aoa, trim_speed_sweep)
from .base import AnalysisOutput, AnalysisType, FigureData

ANALYSES = (
    static.ANALYSIS,
    dynamic.ANALYSIS,
    modes.ANALYSIS,
    prescribed_root_motion.ANALYSIS,
    flutter.ANALYSIS,
    flutter_deformation.ANALYSIS,
    flutter_time_response.ANALYSIS,
    flight_modes.ANALYSIS,
    gust_response.ANALYSIS,
    flight_response.ANALYSIS,
    trim_speed_sweep.ANALYSIS,
    static_polar.ANALYSIS,
    flutter_vs_aoa.ANALYSIS,
    lco_sweep.ANALYSIS,
)

#: analysis type name -> AnalysisType
ANALYSIS_TYPES = {a.name: a for a in ANALYSES}


def analysis_tables(types=None):
    """type name -> settings Table of the given analysis types (default: all registered)."""
    return {name: a.schema for name, a in (types or ANALYSIS_TYPES).items()}


__all__ = ["ANALYSES", "ANALYSIS_TYPES", "AnalysisOutput", "AnalysisType", "FigureData", "analysis_tables"]
