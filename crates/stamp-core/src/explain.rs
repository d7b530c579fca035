//! Why a run found no solution, as data: where planning stood and what it cost.
//!
//! Every run tallies, per TMM edge, the slices and budget it charged, the plans found, the
//! slices without a valid goal sample, the plans rejected by the final check and the start
//! states it was infeasible from ([`RunActivity`], kept in the report but not in its JSON).
//! [`RunReport::explanation`](crate::RunReport::explanation) turns that into an
//! [`Explanation`] of a run without a solution: the most promising partial route (the proposal
//! whose walk along recorded plans got furthest, the latest on ties) with every task edge on it,
//! and the other task edges that consumed slices.

use serde::Serialize;
use std::fmt;

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// A proposal had a complete chain of plans: the run's solution.
    #[default]
    Accepted,
    /// MaxT was spent.
    MaxTime,
    /// The selector proposed no task path.
    NoProposal,
    /// Proposals kept asking for what is already known (every option of the proposed pair
    /// infeasible from where the chain stands): nothing more could be learnt.
    NothingToLearn,
}

impl StopReason {
    /// A short phrase for text output.
    pub fn phrase(self) -> &'static str {
        match self {
            StopReason::Accepted => "a proposal was accepted",
            StopReason::MaxTime => "MaxT spent",
            StopReason::NoProposal => "the selector proposed no task path",
            StopReason::NothingToLearn => "nothing more could be learnt",
        }
    }
}

/// What planning one TMM edge (a task edge in one option) cost and showed over a run, from
/// every start state.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct OptionActivity {
    /// The planning option, e.g. `base+left_arm`.
    pub option: String,
    /// Planner slices run.
    pub slices: u64,
    /// Budget charged (seconds, or nominal Δt per slice in iteration mode).
    pub time: f64,
    /// Plans found and recorded.
    pub plans: u64,
    /// Start states it was tried from.
    pub starts: u64,
    /// Slices in which the goal sampler found no valid state in the target's Q(v).
    pub goal_sampling_failures: u64,
    /// Plans found and then rejected by the final check at the validation resolution.
    pub rejected_plans: u64,
    /// Why it was infeasible from some start, one reason per blocking group (e.g.
    /// `right_arm target unreachable without moving right_arm`); empty if never.
    pub infeasible: Vec<String>,
}

/// What planning one task edge cost and showed over a run: its options that were tried.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TaskEdgeActivity {
    /// Task vertex it leaves.
    pub from: String,
    /// Task vertex it enters.
    pub to: String,
    /// Planner slices run on it, over every option.
    pub slices: u64,
    /// Budget charged to it, over every option.
    pub time: f64,
    /// Its options that were tried, in option order.
    pub options: Vec<OptionActivity>,
}

/// What a run did, as its explanation reads it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunActivity {
    /// Why the run stopped.
    pub stop: StopReason,
    /// Planner slices run.
    pub slices: u64,
    /// Budget charged.
    pub time_spent: f64,
    /// MaxT.
    pub max_time: f64,
    /// Per task edge, in declaration order.
    pub task_edges: Vec<TaskEdgeActivity>,
    /// The most promising partial route: task edge indices, root to goal.
    pub route: Vec<usize>,
    /// How many of the route's edges the chain of recorded plans crossed.
    pub reached: usize,
}

/// One task edge on the most promising route.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteEdge {
    /// Whether the chain of recorded plans from the initial state crosses it.
    pub planned: bool,
    /// What planning it cost and showed.
    #[serde(flatten)]
    pub activity: TaskEdgeActivity,
}

/// Why a run found no solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    /// Why the run stopped.
    pub stop: StopReason,
    /// Planner slices run.
    pub slices: u64,
    /// Budget charged.
    pub time_spent: f64,
    /// MaxT.
    pub max_time: f64,
    /// The most promising partial route, root to goal (empty if nothing was proposed).
    pub route: Vec<RouteEdge>,
    /// The other task edges that consumed slices, most slices first.
    pub elsewhere: Vec<TaskEdgeActivity>,
}

impl RunActivity {
    /// The explanation this activity gives.
    pub fn explanation(&self) -> Explanation {
        let route = self
            .route
            .iter()
            .enumerate()
            .filter_map(|(i, &t)| {
                Some(RouteEdge {
                    planned: i < self.reached,
                    activity: self.task_edges.get(t)?.clone(),
                })
            })
            .collect();
        let mut elsewhere: Vec<TaskEdgeActivity> = self
            .task_edges
            .iter()
            .enumerate()
            .filter(|(t, a)| !self.route.contains(t) && !a.options.is_empty())
            .map(|(_, a)| a.clone())
            .collect();
        // Stable: equal counts keep declaration order.
        elsewhere.sort_by_key(|t| std::cmp::Reverse(t.slices));
        Explanation {
            stop: self.stop,
            slices: self.slices,
            time_spent: self.time_spent,
            max_time: self.max_time,
            route,
            elsewhere,
        }
    }
}

impl Explanation {
    /// The last task vertex the chain of plans reaches on the route (its first vertex if no
    /// plan crosses an edge of it).
    pub fn reached_vertex(&self) -> Option<&str> {
        let last_planned = self.route.iter().take_while(|e| e.planned).last();
        last_planned
            .map(|e| e.activity.to.as_str())
            .or_else(|| self.route.first().map(|e| e.activity.from.as_str()))
    }
}

impl fmt::Display for OptionActivity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.option)?;
        if self.slices > 0 || self.infeasible.is_empty() {
            write!(
                f,
                "{} {}, {:.3} s, {} {}",
                self.slices,
                plural(self.slices, "slice", "slices"),
                self.time,
                self.plans,
                plural(self.plans, "plan", "plans")
            )?;
            if self.goal_sampling_failures > 0 {
                write!(
                    f,
                    ", {} without a valid goal sample",
                    self.goal_sampling_failures
                )?;
            }
            if self.rejected_plans > 0 {
                write!(
                    f,
                    ", {} rejected at the validation resolution",
                    self.rejected_plans
                )?;
            }
            if !self.infeasible.is_empty() {
                f.write_str("; ")?;
            }
        }
        if !self.infeasible.is_empty() {
            write!(f, "infeasible: {}", self.infeasible.join("; "))?;
        }
        Ok(())
    }
}

impl TaskEdgeActivity {
    fn write(&self, f: &mut fmt::Formatter<'_>, note: &str) -> fmt::Result {
        writeln!(
            f,
            "  {} -> {}{note}: {} {}, {:.3} s",
            self.from,
            self.to,
            self.slices,
            plural(self.slices, "slice", "slices"),
            self.time
        )?;
        if self.options.is_empty() {
            return writeln!(f, "    no option tried");
        }
        self.options.iter().try_for_each(|o| writeln!(f, "    {o}"))
    }
}

impl fmt::Display for Explanation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "no solution: {} ({} {}, {:.3} s of {:.3} s)",
            self.stop.phrase(),
            self.slices,
            plural(self.slices, "slice", "slices"),
            self.time_spent,
            self.max_time
        )?;
        if self.route.is_empty() {
            writeln!(f, "no task path was proposed")?;
        } else {
            let mut names: Vec<&str> = vec![&self.route[0].activity.from];
            names.extend(self.route.iter().map(|e| e.activity.to.as_str()));
            writeln!(
                f,
                "most promising route: {} (plans reach {})",
                names.join(" -> "),
                self.reached_vertex().unwrap_or_default()
            )?;
            for e in &self.route {
                let note = if e.planned { " (planned)" } else { "" };
                e.activity.write(f, note)?;
            }
        }
        if !self.elsewhere.is_empty() {
            writeln!(f, "elsewhere:")?;
            for e in &self.elsewhere {
                e.write(f, "")?;
            }
        }
        Ok(())
    }
}

fn plural<'a>(n: u64, one: &'a str, many: &'a str) -> &'a str {
    if n == 1 { one } else { many }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn option(name: &str, slices: u64, infeasible: &[&str]) -> OptionActivity {
        OptionActivity {
            option: name.into(),
            slices,
            time: slices as f64 * 0.5,
            starts: 1,
            goal_sampling_failures: slices / 2,
            infeasible: infeasible.iter().map(|s| s.to_string()).collect(),
            ..OptionActivity::default()
        }
    }

    fn task_edge(from: &str, to: &str, options: Vec<OptionActivity>) -> TaskEdgeActivity {
        TaskEdgeActivity {
            from: from.into(),
            to: to.into(),
            slices: options.iter().map(|o| o.slices).sum(),
            time: options.iter().map(|o| o.time).sum(),
            options,
        }
    }

    fn activity() -> RunActivity {
        RunActivity {
            stop: StopReason::MaxTime,
            slices: 10,
            time_spent: 5.0,
            max_time: 5.0,
            task_edges: vec![
                task_edge("ROOT", "G", vec![option("base", 3, &[])]),
                task_edge("ROOT", "w0", vec![option("base+left_arm", 1, &[])]),
                task_edge(
                    "w0",
                    "G",
                    vec![
                        option("base+left_arm", 4, &[]),
                        option(
                            "left_arm",
                            0,
                            &["base target unreachable without moving base"],
                        ),
                    ],
                ),
                task_edge("w0", "x", vec![option("base", 2, &[])]),
                task_edge("x", "G", vec![]),
            ],
            route: vec![1, 2],
            reached: 1,
        }
    }

    #[test]
    fn the_route_comes_first_and_the_rest_by_slices() {
        let e = activity().explanation();
        assert_eq!(e.route.len(), 2);
        assert!(e.route[0].planned && !e.route[1].planned);
        assert_eq!(e.reached_vertex(), Some("w0"));
        let elsewhere: Vec<_> = e.elsewhere.iter().map(|t| t.slices).collect();
        // ROOT -> G (3) before w0 -> x (2); x -> G was never tried and is left out.
        assert_eq!(elsewhere, [3, 2]);
    }

    #[test]
    fn the_text_names_edges_options_and_their_numbers() {
        let text = activity().explanation().to_string();
        let expected = "\
no solution: MaxT spent (10 slices, 5.000 s of 5.000 s)
most promising route: ROOT -> w0 -> G (plans reach w0)
  ROOT -> w0 (planned): 1 slice, 0.500 s
    base+left_arm: 1 slice, 0.500 s, 0 plans
  w0 -> G: 4 slices, 2.000 s
    base+left_arm: 4 slices, 2.000 s, 0 plans, 2 without a valid goal sample
    left_arm: infeasible: base target unreachable without moving base
elsewhere:
  ROOT -> G: 3 slices, 1.500 s
    base: 3 slices, 1.500 s, 0 plans, 1 without a valid goal sample
  w0 -> x: 2 slices, 1.000 s
    base: 2 slices, 1.000 s, 0 plans, 1 without a valid goal sample
";
        assert_eq!(text, expected);
    }

    #[test]
    fn a_run_that_proposed_nothing_says_so() {
        let a = RunActivity {
            stop: StopReason::NoProposal,
            ..RunActivity::default()
        };
        let text = a.explanation().to_string();
        assert!(
            text.contains("the selector proposed no task path"),
            "{text}"
        );
        assert!(text.contains("no task path was proposed"), "{text}");
        let json = serde_json::to_value(a.explanation()).unwrap();
        assert_eq!(json["stop"], "no_proposal");
        assert_eq!(json["route"], serde_json::json!([]));
    }
}
