"""The paper's comparisons from a study's tables (Fig. 6 diversity, Fig. 7 fitness, Fig. 8
questionnaire), the approach/evade split and estimation accuracy; `analyze` writes them.

    from console.analysis import analyze_study, session_curves
    from console.store.dataset import read_dataset
    analysis = analyze_study(read_dataset("data"), "results")

`session_curves(session_dir)` gives one session's curves for the TUI's summary.
"""

from console.analysis.curves import SessionCurves, session_curves
from console.analysis.report import Analysis, analyze_study

__all__ = ["Analysis", "SessionCurves", "analyze_study", "session_curves"]
