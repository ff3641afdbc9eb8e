//! `ethical-layer replay`: a run folder as one self-contained HTML page that plays its trials
//! back in a browser, as the paper's supplementary videos showed the trials. The page draws the
//! arena to scale with its danger zones, the agents moving with their trails and states, and at
//! every layer cycle the alternatives with their predicted outcomes, the one enforced and the
//! arrow to it (the paper's panel B, figures 5–9), the interpretation module's justification and
//! the law it rests on (MODEL.md §5.6), and the Δq history with a cursor (panel D).
//!
//! Everything comes from the files `run` wrote, read back with [`crate::plot::data`]: positions,
//! headings and states from `traces.csv`; Δq, the enforced alternative, the justification and its
//! law from `dq.csv` (the run writes both sentence and law there, so nothing is re-simulated and a
//! folder replays exactly what its run recorded); the alternatives and their predicted outcomes
//! from `alternatives.csv`; the outcomes from `summary.csv`.
//!
//! The page is `template.html` with `replay.css`, `replay.js` and the data inlined: no network
//! access at all (its Content-Security-Policy forbids any). The data are one JSON block for the
//! run and one per trial, which the script parses only when that trial is shown, so a folder of
//! hundreds of trials opens as fast as one. Positions are stored in millimetres and headings in
//! whole degrees, each as its difference from the previous trace row, and each justification once
//! per trial: the page for experiment 3's five trials at the full 30 Hz is about a tenth of the
//! size of its `traces.csv`. The same folder always gives the same bytes.
//!
//! Two parts: [`command`] (what to replay, where the page goes, a scenario file run first) and
//! [`page`] (the run folder read back and made into the page).

pub(crate) mod command;
pub(crate) mod page;

pub(crate) use command::{ReplayOptions, Rerun, replay_path, where_written};
