//! The one list of task-path selectors. Each line names a selector (its command-line and file
//! name), its label in tables and figures, its colour in figures (RGB), a one-line description
//! and its constructor; [`SelectorKind`] is generated from it, so that a selector is one line
//! here, with its type in a file under `select/` (the MDP selectors without guards share one,
//! [`PlainMdp`], and differ in their line's arguments).

use super::dijkstra::Dijkstra;
use super::guarded::GuardedMdp;
use super::incremental::Extraction;
use super::plain::{FailReward, PlainMdp};
use super::{SelectError, SelectorSetup, TaskPathSelector};

/// Builds a selector for one run.
pub type SelectorConstructor =
    fn(&SelectorSetup<'_>) -> Result<Box<dyn TaskPathSelector>, SelectError>;

/// One selector of the registry.
#[derive(Debug, Clone, Copy)]
pub struct SelectorEntry {
    /// Its handle.
    pub kind: SelectorKind,
    /// The name used on the command line and in files.
    pub name: &'static str,
    /// The short label of tables and figures.
    pub label: &'static str,
    /// The colour that stands for it in figures, as RGB.
    pub colour: [u8; 3],
    /// What it does, in one line (command-line help).
    pub about: &'static str,
    /// Its constructor.
    pub new: SelectorConstructor,
}

/// A constructor's result: the selector, boxed.
fn boxed(
    selector: impl TaskPathSelector + 'static,
) -> Result<Box<dyn TaskPathSelector>, SelectError> {
    Ok(Box::new(selector))
}

/// Generates [`SelectorKind`] (one variant per line, in order), [`SelectorKind::ALL`] and
/// [`SELECTORS`] from the registry's lines, so that the two can never disagree.
macro_rules! registry {
    ($(
        $(#[$doc:meta])*
        $variant:ident: $name:literal, $label:literal, $colour:expr, $about:literal, $new:expr;
    )*) => {
        /// A task-path selector: a handle on its entry of the registry ([`SELECTORS`]).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum SelectorKind {
            $($(#[$doc])* $variant,)*
        }

        impl SelectorKind {
            /// Every selector, in the registry's order.
            pub const ALL: [SelectorKind; [$(SelectorKind::$variant),*].len()] =
                [$(SelectorKind::$variant),*];
        }

        /// Every selector's entry, in [`SelectorKind::ALL`] order.
        pub static SELECTORS: [SelectorEntry; SelectorKind::ALL.len()] = [$(SelectorEntry {
            kind: SelectorKind::$variant,
            name: $name,
            label: $label,
            colour: $colour,
            about: $about,
            new: $new,
        },)*];
    };
}

registry! {
    /// Dijkstra over edge costs, the earlier TMM work (the paper's "Dij." rows).
    Dijkstra: "dijkstra", "Dij.", [0x1f, 0x6f, 0xd0],
        "Dijkstra over edge costs, the earlier TMM work",
        |s| boxed(Dijkstra::new(s)?);
    /// The MDP of Eq. 1–3 with each edge without a plan worth its plan bound (D17), path by
    /// each edge's contribution T·(R + γV − R_Fail) over every enabled option (D22), with a
    /// stall guard (Fail dominant
    /// after [`STALL_PROPOSALS`](super::guarded::STALL_PROPOSALS) proposals in a row without a
    /// plan) and a budget guard (Dijkstra completes the run when the budget runs low); a run
    /// answers with the most probable complete chain it holds (D23). The default.
    Mdp: "mdp", "MDP", [0xe0, 0x40, 0x10],
        "the MDP with each untried edge worth its plan bound, path by the best edge over every option, with stall and budget guards (the default)",
        |s| boxed(GuardedMdp::new(s)?);
    /// The paper's MDP as written (Fail rewarded −10000), path extracted by argmax T·R.
    MdpPaper: "mdp-paper", "MDP-P", [0x7b, 0x3f, 0xa0],
        "the paper's MDP as written, path by argmax T·R",
        |s| boxed(PlainMdp::new(s, Extraction::Paper, FailReward::AsGiven));
    /// The MDP of Eq. 1–3 with Fail dominant, path by each successor's contribution.
    MdpDominant: "mdp-dominant", "MDP-D", [0xc8, 0x8a, 0x00],
        "the MDP with Fail dominant, path by each successor's contribution",
        |s| boxed(PlainMdp::new(s, Extraction::Contribution, FailReward::Dominant));
    /// The paper's MDP, path extracted by argmax T·(R + γV): a named variant.
    MdpLookahead: "mdp-lookahead", "MDP-LA", [0x1a, 0x9a, 0x3a],
        "the paper's MDP, path by argmax T·(R + γV)",
        |s| boxed(PlainMdp::new(s, Extraction::Lookahead, FailReward::AsGiven));
    /// The default with Eq. 1's constant h (½) for every edge without a plan: a named
    /// variant, the default before D17.
    MdpHalf: "mdp-half", "MDP-H", [0x00, 0x8c, 0x8c],
        "the default MDP with Eq. 1's constant h for every untried edge",
        |s| boxed(GuardedMdp::half(s)?);
}

impl SelectorKind {
    /// Its entry of the registry.
    pub fn entry(self) -> &'static SelectorEntry {
        &SELECTORS[self as usize]
    }

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        self.entry().name
    }

    /// The short label of tables and figures ("Dij.", "MDP", …).
    pub fn label(self) -> &'static str {
        self.entry().label
    }

    /// The colour that stands for the selector in figures, as RGB.
    pub fn colour(self) -> [u8; 3] {
        self.entry().colour
    }

    /// What the selector does, in one line.
    pub fn about(self) -> &'static str {
        self.entry().about
    }

    /// A selector for one run.
    pub fn build(
        self,
        setup: &SelectorSetup<'_>,
    ) -> Result<Box<dyn TaskPathSelector>, SelectError> {
        (self.entry().new)(setup)
    }

    /// The selector of a name, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        SELECTORS.iter().find(|e| e.name == name).map(|e| e.kind)
    }

    /// Every selector's name and description, one per line: for command-line help.
    pub fn descriptions() -> String {
        let width = SELECTORS.iter().map(|e| e.name.len()).max().unwrap_or(0);
        let lines: Vec<String> = SELECTORS
            .iter()
            .map(|e| format!("  {:width$}  {}", e.name, e.about))
            .collect();
        lines.join("\n")
    }

    /// The names of every selector, comma-separated: for messages.
    pub fn names() -> String {
        let names: Vec<&str> = SELECTORS.iter().map(|e| e.name).collect();
        names.join(", ")
    }

    /// Parses a name, or says which names there are: the one message every command line and
    /// problem file gives.
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::from_name(name).ok_or_else(|| {
            format!(
                "unknown selector '{name}' (expected one of {})",
                Self::names()
            )
        })
    }
}

impl std::fmt::Display for SelectorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for SelectorKind {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for SelectorKind {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = <std::borrow::Cow<'de, str>>::deserialize(deserializer)?;
        Self::parse(&name).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_is_its_own_entry_and_names_labels_and_colours_are_distinct() {
        for (i, kind) in SelectorKind::ALL.into_iter().enumerate() {
            assert_eq!(kind.entry().kind, kind);
            assert_eq!(SELECTORS[i].kind, kind);
            assert_eq!(SelectorKind::parse(kind.name()), Ok(kind));
        }
        for (i, a) in SELECTORS.iter().enumerate() {
            for b in &SELECTORS[i + 1..] {
                assert_ne!(a.name, b.name);
                assert_ne!(a.label, b.label);
                assert_ne!(a.colour, b.colour);
            }
        }
    }

    #[test]
    fn unknown_names_are_refused_with_every_name_listed() {
        let message = SelectorKind::parse("astar").unwrap_err();
        assert!(message.starts_with("unknown selector 'astar' (expected one of dijkstra, mdp, "));
        let listed: Vec<&str> = SELECTORS.iter().map(|e| e.name).collect();
        assert!(
            message.ends_with(&format!("{})", listed.join(", "))),
            "{message}"
        );
    }

    #[test]
    fn kinds_serialise_as_their_names_and_back() {
        let json = serde_json::to_string(&SelectorKind::ALL).unwrap();
        assert!(
            json.starts_with(r#"["dijkstra","mdp","mdp-paper","mdp-dominant","mdp-lookahead""#)
        );
        let back: Vec<SelectorKind> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, SelectorKind::ALL);
        assert!(serde_json::from_str::<SelectorKind>(r#""astar""#).is_err());
    }
}
