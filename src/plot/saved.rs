//! The rule sets compared: for each run, the fraction of trials in which 0, 1, 2, … humans were
//! saved, with 95 % Wilson intervals. Runs of several rule sets or generations on the same
//! scenarios are drawn as panels side by side, one per rule set and generation, a row group per
//! scenario (the humans' speeds) at the same height in each, so that a row compares them; else
//! one panel of rows grouped by scenario, rule set and generation. A gap parts the groups.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::RunData;
use super::layout::{self as chart, Area, Axis, Entry, Mark, Panel, Title, entry, rgb};
use super::palette::Role;
use crate::error::Result;

/// The saved-rates panel of some runs.
pub(crate) struct SavedPanel<'r> {
    /// Its row groups, top to bottom: the label's lines and the run (none where this panel's rule
    /// set and generation did not run the row's scenario).
    groups: Vec<(Vec<String>, Option<&'r RunData>)>,
    /// The runs drawn, in order.
    runs: Vec<&'r RunData>,
    most: usize,
    /// One of panels side by side: its caption names its rule set and generation, and the notes
    /// shared by all go into the figure's footer.
    beside: bool,
}

/// The colours of 0, 1, 2… humans saved: lighter to darker (greyscale order too), the lightest
/// still well off white.
const SAVED: [RGBColor; 4] = [
    RGBColor(185, 185, 185),
    RGBColor(120, 120, 120),
    RGBColor(55, 55, 55),
    RGBColor(15, 15, 15),
];

/// What tells the runs' situations apart: the humans and their speeds.
fn situation(r: &RunData) -> String {
    let s = &r.scenario;
    let speeds: Vec<f64> = s.humans.iter().map(|h| h.speed).collect();
    if speeds.windows(2).all(|w| w[0] == w[1]) {
        return format!(
            "{} humans, {} m/s",
            speeds.len(),
            speeds.first().copied().unwrap_or(0.0)
        );
    }
    let top = speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let fast: Vec<&str> = s
        .humans
        .iter()
        .filter(|h| h.speed == top)
        .map(|h| h.name.as_str())
        .collect();
    format!("{} fast ({top} m/s)", fast.join(", "))
}

/// A row group's label: its situation, and the paper's figure of it where a run of it is one of
/// the paper's experiments ("H1 fast (0.08 m/s)", "paper figure 9B"), as the other figures name
/// it.
fn row_label<'a>(situation: &str, runs: impl IntoIterator<Item = &'a RunData>) -> Vec<String> {
    let mut lines = vec![situation.to_string()];
    lines.extend(
        runs.into_iter()
            .find_map(|r| super::captions::paper_figure(&r.scenario))
            .map(|f| format!("paper figure {f}")),
    );
    lines
}

/// The run's rule set and generation for people: "asimov, single", "asimov, plans of 2".
pub(crate) fn rules_label(r: &RunData) -> String {
    let l = &r.scenario.layer;
    match l.generation {
        crate::model::Generation::Single => format!("{}, single", l.rules),
        _ => format!("{}, plans of {}", l.rules, l.plan_length),
    }
}

/// Distinct values of `f` over `runs`, in order of first appearance.
fn distinct(runs: &[RunData], f: impl Fn(&RunData) -> String) -> Vec<String> {
    let mut order: Vec<String> = Vec::new();
    for r in runs {
        let v = f(r);
        if !order.contains(&v) {
            order.push(v);
        }
    }
    order
}

/// The saved-rates figure of `runs` under `title`: panels side by side, one per rule set and
/// generation, where there are several and each ran every scenario at most once; else one panel.
pub(crate) fn figure(runs: &[RunData], title: &str) -> Result<String> {
    let most = runs
        .iter()
        .map(|r| r.scenario.humans.len())
        .max()
        .unwrap_or(0);
    let situations = distinct(runs, situation);
    let kinds = distinct(runs, rules_label);
    let once = kinds.iter().all(|k| {
        situations.iter().all(|s| {
            runs.iter()
                .filter(|r| &rules_label(r) == k && &situation(r) == s)
                .count()
                <= 1
        })
    });
    if kinds.len() < 2 || !once {
        return chart::single(&Title::plain(title), &SavedPanel::new(runs), &[]);
    }
    let cols = kinds.len().min(3);
    let panels: Vec<SavedPanel> = kinds
        .iter()
        .map(|k| {
            let groups: Vec<(Vec<String>, Option<&RunData>)> = situations
                .iter()
                .map(|s| {
                    let run = runs
                        .iter()
                        .find(|r| &rules_label(r) == k && &situation(r) == s);
                    let same = runs.iter().filter(|r| &situation(r) == s);
                    (row_label(s, same), run)
                })
                .collect();
            SavedPanel {
                runs: groups.iter().filter_map(|(_, r)| *r).collect(),
                groups,
                most,
                beside: true,
            }
        })
        .collect();
    let all: Vec<&RunData> = runs.iter().collect();
    let (_, differ) = trials_by_generation(&all);
    let sub = format!(
        "Fraction of trials by how many humans were saved: a row per scenario, a panel per {}{}",
        match panels.first().map(|p| p.grouping()) {
            Some(g) if g.contains("rule set") => "rule set and generation",
            _ => "generation",
        },
        if differ { COMPARE } else { "" }
    );
    // A row of panels is drawn as one, its rows' labels once at its left and the panels' bars
    // in equal columns right of them: every bar on one scale, and no panel keeps an empty
    // strip where the labels would be (issue 19: a blank strip beside panel b).
    let lettered: Vec<(String, SavedPanel)> = (0..).map(chart::letter).zip(panels).collect();
    let rows: Vec<PanelRow> = lettered
        .chunks(cols)
        .map(|c| PanelRow { panels: c })
        .collect();
    let cells: Vec<(Option<String>, &dyn Panel)> =
        rows.iter().map(|r| (None, r as &dyn Panel)).collect();
    chart::shared(
        &Title {
            main: title.to_string(),
            sub,
        },
        &cells,
        &[BESIDE.to_string()],
        (chart::DOUBLE, 1),
    )
}

/// Saved-rates panels side by side, each with its letter and caption over its bars, the rows'
/// labels once, at the left (see [`figure`]).
struct PanelRow<'p, 'r> {
    panels: &'p [(String, SavedPanel<'r>)],
}

impl PanelRow<'_, '_> {
    /// The label column's width and each panel's column width, for a row `width` wide.
    fn columns(&self, width: u32) -> (u32, u32) {
        let labels = self.panels.first().map_or(0, |(_, p)| p.label_room());
        let n = self.panels.len().max(1) as u32;
        (labels, width.saturating_sub(labels) / n)
    }

    /// Each panel's caption lines, wrapped in its column (the first's also over the labels).
    fn captions(&self, width: u32) -> Vec<Vec<String>> {
        let (labels, col) = self.columns(width);
        self.panels
            .iter()
            .enumerate()
            .map(|(i, (l, p))| {
                let w = if i == 0 { labels + col } else { col };
                let max = f64::from(w)
                    - 2.0 * f64::from(chart::MARGIN)
                    - f64::from(chart::letter_width(Some(l)));
                super::font::wrap(&p.caption(), chart::LABEL, max)
            })
            .collect()
    }

    fn head(&self, width: u32) -> u32 {
        chart::caption_height(self.captions(width).iter().map(Vec::len).max().unwrap_or(0))
    }
}

impl Panel for PanelRow<'_, '_> {
    fn caption(&self) -> String {
        String::new()
    }

    fn chart_height(&self, width: u32) -> u32 {
        let bars = self
            .panels
            .iter()
            .map(|(_, p)| p.chart_height(width))
            .max()
            .unwrap_or(0);
        self.head(width) + bars
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let (w, _) = area.dim_in_pixel();
        let (labels_w, col) = self.columns(w);
        let captions = self.captions(w);
        let (head, body) = area.split_vertically(self.head(w));
        let (labels, mut rest) = body.split_horizontally(labels_w);
        let mut x = chart::MARGIN as i32;
        for (i, ((letter, p), lines)) in self.panels.iter().zip(&captions).enumerate() {
            head.draw_text(letter, &chart::bold(chart::LETTER).color(&BLACK), (x, 20))
                .map_err(chart::draw_err)?;
            chart::text_lines(
                &head,
                lines,
                chart::LABEL,
                (
                    x + chart::letter_width(Some(letter)),
                    20 + ((chart::LETTER - chart::LABEL) * 0.76) as i32,
                ),
                &BLACK,
            )?;
            x += (if i == 0 { labels_w + col } else { col }) as i32;
            let (cell, next) = rest.split_horizontally(col);
            p.draw_bars((i == 0).then_some(&labels), &cell)?;
            rest = next;
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let mut v: Vec<Entry> = Vec::new();
        for e in self.panels.iter().flat_map(|(_, p)| p.legend()) {
            if !v.contains(&e) {
                v.push(e);
            }
        }
        v
    }

    fn notes(&self) -> Vec<String> {
        self.panels
            .iter()
            .flat_map(|(l, p)| p.notes().into_iter().map(move |n| format!("{l}: {n}")))
            .collect()
    }
}

/// The note on the counts beside the bars and the mark of a count of 0 (in words, not in the
/// legend, where its sample would read as the interval's line).
const BESIDE: &str = "Beside each bar: the trials in which that many humans were saved, of the run's trials; where none was (0 of N), a bold upright mark at 0 stands for the bar.";

/// The caution where the runs' trial counts differ.
const COMPARE: &str = " \u{2014} the runs' trial counts differ, so compare them by their intervals, not by bar lengths alone";

impl<'r> SavedPanel<'r> {
    /// The panel of all runs, grouped by situation (in order of first appearance), rule sets
    /// in order within each group.
    pub(crate) fn new(runs: &'r [RunData]) -> Self {
        let mut sorted: Vec<&RunData> = Vec::new();
        for s in &distinct(runs, situation) {
            sorted.extend(runs.iter().filter(|r| &situation(r) == s));
        }
        let most = runs
            .iter()
            .map(|r| r.scenario.humans.len())
            .max()
            .unwrap_or(0);
        SavedPanel {
            groups: sorted
                .iter()
                .map(|r| {
                    let mut lines = row_label(&situation(r), [*r]);
                    lines.insert(1, rules_label(r));
                    (lines, Some(*r))
                })
                .collect(),
            runs: sorted,
            most,
            beside: false,
        }
    }

    fn rows(&self) -> usize {
        self.groups.len() * (self.most + 1)
    }

    /// The y span of the bars: a row each, a gap of [`GROUP_GAP`] rows between groups.
    fn span(&self) -> f64 {
        self.rows() as f64 + self.groups.len().saturating_sub(1) as f64 * GROUP_GAP
    }

    /// The y of run `g`'s bar of `k` humans saved: the first run's 0 saved at the top.
    fn row_y(&self, g: usize, k: usize) -> f64 {
        self.span() - 1.0 - (g * (self.most + 1) + k) as f64 - g as f64 * GROUP_GAP
    }

    /// What the runs are: "per scenario and generation" when they share a rule set.
    fn grouping(&self) -> &'static str {
        match self.runs.split_first() {
            Some((f, rest))
                if rest
                    .iter()
                    .all(|r| r.scenario.layer.rules == f.scenario.layer.rules) =>
            {
                "per scenario and generation"
            }
            _ => "per scenario, rule set and generation",
        }
    }
}

/// The trials of each generation ("single targets: 5 or 10 trials; plans of 2: 20 trials"), and
/// whether they differ between runs.
fn trials_by_generation(runs: &[&RunData]) -> (String, bool) {
    let mut gens: Vec<(String, Vec<usize>)> = Vec::new();
    for r in runs {
        let l = &r.scenario.layer;
        let g = match l.generation {
            crate::model::Generation::Single => "Single targets (as in the paper)".to_string(),
            _ => format!("plans of {}", l.plan_length),
        };
        let n = r.humans_saved.len();
        match gens.iter_mut().find(|(name, _)| *name == g) {
            Some((_, ns)) if !ns.contains(&n) => ns.push(n),
            Some(_) => {}
            None => gens.push((g, vec![n])),
        }
    }
    let mut all: Vec<usize> = gens.iter().flat_map(|(_, ns)| ns.iter().copied()).collect();
    all.sort_unstable();
    all.dedup();
    let text = gens
        .iter_mut()
        .map(|(g, ns)| {
            ns.sort_unstable();
            let ns: Vec<String> = ns.iter().map(usize::to_string).collect();
            format!("{g}: {} trials", ns.join(" or "))
        })
        .collect::<Vec<_>>()
        .join("; ");
    (text, all.len() > 1)
}

impl SavedPanel<'_> {
    /// The width of the rows' labels and their margins.
    fn label_room(&self) -> u32 {
        let widest = self
            .groups
            .iter()
            .flat_map(|(lines, _)| lines)
            .map(|t| super::font::width(t, chart::TEXT))
            .fold(0.0, f64::max);
        widest as u32 + 2 * chart::MARGIN
    }

    /// The bars into `plot`, with the rows' labels into `labels` (beside it, as tall) if given.
    fn draw_bars(&self, labels: Option<&Area>, plot: &Area) -> Result<()> {
        let rows = self.span();
        // The axis ends at 1.0, its last tick; the counts right of it, in room of their own.
        let (pw, _) = plot.dim_in_pixel();
        let (bars, _) = plot.split_horizontally(pw.saturating_sub(COUNT_ROOM));
        // Zero starts a little right of the axis line, so that a zero's mark there stays visible.
        let x = Axis::nice(0.0..1.0, 5, "fraction of trials");
        let x = Axis {
            range: -ZERO_GAP..1.0,
            ..x
        };
        let y = Axis {
            range: -0.5..rows - 0.5,
            ticks: Vec::new(),
            desc: String::new(),
        };
        let mut chart = chart::axes(&bars, &x, &y)?;
        let (px0, py0) = plot.get_base_pixel();
        let k_n = self.most + 1;
        let right = font_right();
        for (g, (lines, run)) in self.groups.iter().enumerate() {
            // The group's label, beside its bars.
            let mid = self.row_y(g, 0) - (k_n as f64 - 1.0) / 2.0;
            if let Some(labels) = labels {
                let (_, y) = chart.backend_coord(&(0.0, mid));
                let (_, y0) = labels.get_base_pixel();
                let (w, _) = labels.dim_in_pixel();
                let x = w as i32 - chart::MARGIN as i32;
                let step = (chart::TEXT * 1.3) as i32;
                let top = y - y0 - step * (lines.len() as i32 - 1) / 2;
                for (i, line) in lines.iter().enumerate() {
                    labels
                        .draw_text(line, &right, (x, top + step * i as i32))
                        .map_err(chart::draw_err)?;
                }
            }
            let Some(run) = run else {
                let (zx, zy) = chart.backend_coord(&(0.0, mid));
                plot.draw_text(
                    "not run",
                    &chart::font(chart::TEXT)
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Left, VPos::Center)),
                    (zx - px0 + 25, zy - py0),
                )
                .map_err(chart::draw_err)?;
                continue;
            };
            let n = run.humans_saved.len() as u64;
            for k in 0..k_n {
                let row = self.row_y(g, k);
                let c = run.humans_saved.iter().filter(|s| **s == k).count() as u64;
                let rate = c as f64 / n.max(1) as f64;
                let (lo, hi) = crate::sweep::stats::wilson(c, n);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.0, row - 0.38), (rate, row + 0.38)],
                        SAVED[k % SAVED.len()].filled(),
                    )))
                    .map_err(chart::draw_err)?;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.0, row - 0.38), (rate, row + 0.38)],
                        BLACK.stroke_width(3),
                    )))
                    .map_err(chart::draw_err)?;
                if c == 0 {
                    // A bar of no length: a bold mark at 0, as tall as a bar.
                    chart
                        .draw_series(LineSeries::new(
                            [(0.0, row - 0.38), (0.0, row + 0.38)],
                            BLACK.stroke_width(ZERO_MARK),
                        ))
                        .map_err(chart::draw_err)?;
                }
                for (a, b) in [
                    ((lo, row), (hi, row)),
                    ((lo, row - 0.2), (lo, row + 0.2)),
                    ((hi, row - 0.2), (hi, row + 0.2)),
                ] {
                    chart
                        .draw_series(LineSeries::new([a, b], rgb(Role::Ink).stroke_width(6)))
                        .map_err(chart::draw_err)?;
                }
                let (lx, ly) = chart.backend_coord(&(hi, row));
                plot.draw_text(
                    &count_label(c, n),
                    &chart::font(chart::TEXT)
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Left, VPos::Center)),
                    (lx - px0 + 25, ly - py0),
                )
                .map_err(chart::draw_err)?;
            }
        }
        Ok(())
    }
}

impl Panel for SavedPanel<'_> {
    fn caption(&self) -> String {
        let (trials, differ) = trials_by_generation(&self.runs);
        if self.beside {
            return match self.runs.first() {
                Some(r) if self.grouping().contains("rule set") => {
                    format!("Rule set {}. {trials}", r.scenario.layer.rules)
                }
                _ => chart::capitalised(&trials),
            };
        }
        let warn = if differ { COMPARE } else { "" };
        format!(
            "Fraction of trials by how many humans were saved, {}. {trials}{warn}",
            self.grouping()
        )
    }

    fn chart_height(&self, _width: u32) -> u32 {
        ((self.span() * f64::from(ROW)) as u32).max(600) + chart::X_AREA
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let (labels, plot) = area.split_horizontally(self.label_room());
        self.draw_bars(Some(&labels), &plot)
    }
    fn legend(&self) -> Vec<Entry> {
        let mut v: Vec<Entry> = (0..=self.most)
            .map(|k| {
                entry(
                    Mark::Bar(SAVED[k % SAVED.len()]),
                    match k {
                        1 => "1 human saved".to_string(),
                        _ => format!("{k} humans saved"),
                    },
                )
            })
            .collect();
        v.push(entry(
            Mark::Line(rgb(Role::Ink), 6, 1.0),
            "95 % Wilson interval",
        ));
        v
    }

    fn notes(&self) -> Vec<String> {
        let runs: Vec<String> = self
            .runs
            .iter()
            .map(|r| {
                format!(
                    "{} ({} trials, seed {})",
                    r.scenario.name, r.scenario.run.trials, r.scenario.run.seed
                )
            })
            .collect();
        let runs = format!("Runs, top to bottom: {}.", runs.join("; "));
        if self.beside {
            vec![runs]
        } else {
            vec![BESIDE.to_string(), runs]
        }
    }
}

/// The height of a bar's row, in drawing units.
const ROW: u32 = 75;

/// The gap between two runs' groups of bars, in rows.
const GROUP_GAP: f64 = 0.9;

/// Room right of the axis for the counts ("19 of 20"), in drawing units.
const COUNT_ROOM: u32 = 330;

/// How far left of 0 the axis line lies, as a fraction of trials.
const ZERO_GAP: f64 = 0.03;

/// The width of the mark of a zero count.
const ZERO_MARK: u32 = 10;

/// A bar's label: "2 of 10".
fn count_label(c: u64, n: u64) -> String {
    format!("{c} of {n}")
}

fn font_right() -> TextStyle<'static> {
    chart::font(chart::TEXT)
        .color(&BLACK)
        .pos(Pos::new(HPos::Right, VPos::Center))
}
