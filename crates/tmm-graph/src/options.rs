//! Joint groups and planning options.
//!
//! A robot declares its joint groups in a [`GroupCatalog`] (say a mobile manipulator's `base` 3
//! and `arm` 7). A [`PlanningOption`] is a non-empty set of those groups, stored as a
//! [`GroupSet`] bitset; it names the state space Space(e) a TMM edge plans in.

use std::fmt;

use thiserror::Error;

/// The largest number of groups a [`GroupCatalog`] may hold (the width of a [`GroupSet`]).
pub const MAX_GROUPS: usize = 32;

/// The largest catalog [`all_nonempty_options`] enumerates (2^16 − 1 options).
pub const MAX_ENUMERATED_GROUPS: usize = 16;

/// Separator between group names in a displayed or parsed [`PlanningOption`].
pub const GROUP_SEPARATOR: char = '+';

/// What was wrong with a group catalog or a planning option.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum OptionError {
    /// The catalog was given no groups.
    #[error("a group catalog needs at least one joint group")]
    EmptyCatalog,
    /// More groups than a [`GroupSet`] can hold.
    #[error("a group catalog holds at most {max} groups, {count} were given")]
    TooManyGroups {
        /// Number of groups given.
        count: usize,
        /// [`MAX_GROUPS`].
        max: usize,
    },
    /// A group name is empty, or contains the separator or whitespace.
    #[error(
        "group {index} has an invalid name {name:?}: names must be non-empty, without whitespace or '{GROUP_SEPARATOR}'"
    )]
    InvalidGroupName {
        /// Position of the group in the catalog input.
        index: usize,
        /// The offending name.
        name: String,
    },
    /// Two groups share a name.
    #[error("group name {name:?} appears twice (groups {first} and {second})")]
    DuplicateGroupName {
        /// The repeated name.
        name: String,
        /// Position of the first occurrence.
        first: usize,
        /// Position of the second occurrence.
        second: usize,
    },
    /// A group was declared with dimension 0.
    #[error(
        "group {name:?} has dimension 0; every joint group needs at least one degree of freedom"
    )]
    ZeroDimension {
        /// The group's name.
        name: String,
    },
    /// The catalog is too large to enumerate all its subsets.
    #[error(
        "cannot enumerate all options of a catalog with {count} groups (at most {max}); list the options instead"
    )]
    TooManyGroupsToEnumerate {
        /// Number of groups in the catalog.
        count: usize,
        /// [`MAX_ENUMERATED_GROUPS`].
        max: usize,
    },
    /// An option text or name list held no group.
    #[error("a planning option needs at least one joint group, got {text:?}")]
    EmptyOption {
        /// The text that was parsed.
        text: String,
    },
    /// An option names a group the catalog does not have.
    #[error("unknown joint group {name:?} at position {position} of option {text:?}")]
    UnknownGroup {
        /// The unknown name.
        name: String,
        /// Its position (0-based) among the option's group names.
        position: usize,
        /// The whole option text.
        text: String,
    },
    /// An option names the same group twice.
    #[error("joint group {name:?} appears twice in option {text:?}")]
    RepeatedGroup {
        /// The repeated name.
        name: String,
        /// The whole option text.
        text: String,
    },
    /// A group set holds bits the catalog has no group for.
    #[error("group set {bits:#b} refers to groups beyond the catalog's {count}")]
    GroupOutOfCatalog {
        /// The raw bits.
        bits: u32,
        /// Number of groups in the catalog.
        count: usize,
    },
}

/// One named joint group and its number of degrees of freedom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointGroup {
    name: String,
    dimension: usize,
}

impl JointGroup {
    /// The group's name, e.g. `arm`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Degrees of freedom of the group, e.g. 7 for a 7-joint arm, 3 for a planar base (SE(2)).
    pub fn dimension(&self) -> usize {
        self.dimension
    }
}

/// The robot-defined joint groups, in declaration order; group `i` is bit `i` of a [`GroupSet`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GroupCatalog {
    groups: Vec<JointGroup>,
}

impl GroupCatalog {
    /// Builds a catalog from `(name, dimension)` pairs, in order.
    ///
    /// Names must be unique, non-empty and free of whitespace and `+`; dimensions must be ≥ 1.
    pub fn new<N: Into<String>>(
        groups: impl IntoIterator<Item = (N, usize)>,
    ) -> Result<Self, OptionError> {
        let mut built: Vec<JointGroup> = Vec::new();
        for (index, (name, dimension)) in groups.into_iter().enumerate() {
            let name = name.into();
            if index >= MAX_GROUPS {
                return Err(OptionError::TooManyGroups {
                    count: index + 1,
                    max: MAX_GROUPS,
                });
            }
            if name.is_empty()
                || name.contains(GROUP_SEPARATOR)
                || name.chars().any(char::is_whitespace)
            {
                return Err(OptionError::InvalidGroupName { index, name });
            }
            if let Some(first) = built.iter().position(|g| g.name == name) {
                return Err(OptionError::DuplicateGroupName {
                    name,
                    first,
                    second: index,
                });
            }
            if dimension == 0 {
                return Err(OptionError::ZeroDimension { name });
            }
            built.push(JointGroup { name, dimension });
        }
        if built.is_empty() {
            return Err(OptionError::EmptyCatalog);
        }
        Ok(Self { groups: built })
    }

    /// Number of groups.
    pub fn len(&self) -> usize {
        self.groups.len()
    }

    /// Always false: a catalog holds at least one group.
    pub fn is_empty(&self) -> bool {
        self.groups.is_empty()
    }

    /// The groups in declaration order.
    pub fn groups(&self) -> &[JointGroup] {
        &self.groups
    }

    /// The group at `index`, if any.
    pub fn group(&self, index: usize) -> Option<&JointGroup> {
        self.groups.get(index)
    }

    /// Index of the group called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g.name == name)
    }

    /// The set of every group in the catalog.
    pub fn full_set(&self) -> GroupSet {
        GroupSet::first_n(self.groups.len())
    }

    /// Dimension of the robot's full planning space (the sum over all groups).
    pub fn total_dimension(&self) -> usize {
        self.groups.iter().map(|g| g.dimension).sum()
    }

    /// Checks that `set` names only groups of this catalog.
    pub fn check(&self, set: GroupSet) -> Result<(), OptionError> {
        if set.bits() & !self.full_set().bits() != 0 {
            return Err(OptionError::GroupOutOfCatalog {
                bits: set.bits(),
                count: self.len(),
            });
        }
        Ok(())
    }
}

/// A set of group indices of a [`GroupCatalog`], as a bitset (bit `i` = group `i`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct GroupSet(u32);

impl GroupSet {
    /// The empty set.
    pub const EMPTY: GroupSet = GroupSet(0);

    /// A set from raw bits.
    pub const fn from_bits(bits: u32) -> Self {
        Self(bits)
    }

    /// The raw bits.
    pub const fn bits(self) -> u32 {
        self.0
    }

    /// The set `{0, 1, …, n−1}`; `n` is clamped to [`MAX_GROUPS`].
    pub fn first_n(n: usize) -> Self {
        if n >= MAX_GROUPS {
            Self(u32::MAX)
        } else {
            Self((1u32 << n) - 1)
        }
    }

    /// The set holding only group `index`, or `None` if `index ≥` [`MAX_GROUPS`].
    pub fn single(index: usize) -> Option<Self> {
        (index < MAX_GROUPS).then(|| Self(1u32 << index))
    }

    /// Whether group `index` is in the set.
    pub fn contains(self, index: usize) -> bool {
        index < MAX_GROUPS && self.0 & (1u32 << index) != 0
    }

    /// The set with group `index` added; `None` if `index ≥` [`MAX_GROUPS`].
    pub fn with(self, index: usize) -> Option<Self> {
        Self::single(index).map(|s| self.union(s))
    }

    /// Union of two sets.
    pub const fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// Intersection of two sets.
    pub const fn intersection(self, other: Self) -> Self {
        Self(self.0 & other.0)
    }

    /// Whether every group of `self` is in `other`.
    pub const fn is_subset_of(self, other: Self) -> bool {
        self.0 & !other.0 == 0
    }

    /// Whether the set is empty.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Number of groups in the set.
    pub const fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Group indices in ascending order.
    pub fn indices(self) -> impl Iterator<Item = usize> {
        (0..MAX_GROUPS).filter(move |&i| self.contains(i))
    }
}

/// A planning option: the non-empty set of joint groups a TMM edge plans in (its Space(e)).
///
/// The option itself does not know group names or dimensions; ask it with its [`GroupCatalog`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PlanningOption {
    /// The groups whose joints move along an edge with this option; all others stay fixed.
    pub groups: GroupSet,
}

impl PlanningOption {
    /// An option from a group set; fails if the set is empty or exceeds the catalog.
    pub fn new(groups: GroupSet, catalog: &GroupCatalog) -> Result<Self, OptionError> {
        if groups.is_empty() {
            return Err(OptionError::EmptyOption {
                text: String::new(),
            });
        }
        catalog.check(groups)?;
        Ok(Self { groups })
    }

    /// An option from group names, e.g. `["base", "arm"]`.
    pub fn from_names<S: AsRef<str>>(
        names: &[S],
        catalog: &GroupCatalog,
    ) -> Result<Self, OptionError> {
        let text = names
            .iter()
            .map(AsRef::as_ref)
            .collect::<Vec<_>>()
            .join(&GROUP_SEPARATOR.to_string());
        Self::from_name_iter(names.iter().map(AsRef::as_ref), &text, catalog)
    }

    /// Parses `base+arm` style text (names joined by `+`, spaces around names allowed).
    pub fn parse(text: &str, catalog: &GroupCatalog) -> Result<Self, OptionError> {
        if text.trim().is_empty() {
            return Err(OptionError::EmptyOption {
                text: text.to_owned(),
            });
        }
        Self::from_name_iter(text.split(GROUP_SEPARATOR).map(str::trim), text, catalog)
    }

    fn from_name_iter<'a>(
        names: impl Iterator<Item = &'a str>,
        text: &str,
        catalog: &GroupCatalog,
    ) -> Result<Self, OptionError> {
        let mut groups = GroupSet::EMPTY;
        for (position, name) in names.enumerate() {
            let index = catalog
                .index_of(name)
                .ok_or_else(|| OptionError::UnknownGroup {
                    name: name.to_owned(),
                    position,
                    text: text.to_owned(),
                })?;
            if groups.contains(index) {
                return Err(OptionError::RepeatedGroup {
                    name: name.to_owned(),
                    text: text.to_owned(),
                });
            }
            groups = groups.union(GroupSet(1u32 << index));
        }
        if groups.is_empty() {
            return Err(OptionError::EmptyOption {
                text: text.to_owned(),
            });
        }
        Ok(Self { groups })
    }

    /// Dimension of the option's state space: the sum of its groups' dimensions.
    ///
    /// Groups beyond the catalog contribute nothing (options built through this crate have none).
    pub fn dim(&self, catalog: &GroupCatalog) -> usize {
        self.groups
            .indices()
            .filter_map(|i| catalog.group(i))
            .map(JointGroup::dimension)
            .sum()
    }

    /// A displayable form naming the groups in catalog order, e.g. `base+arm`.
    pub fn display<'a>(&self, catalog: &'a GroupCatalog) -> OptionDisplay<'a> {
        OptionDisplay {
            option: *self,
            catalog,
        }
    }

    /// The display form as a `String`.
    pub fn name(&self, catalog: &GroupCatalog) -> String {
        self.display(catalog).to_string()
    }
}

/// Displays a [`PlanningOption`] with its catalog's group names; see [`PlanningOption::display`].
#[derive(Debug, Clone, Copy)]
pub struct OptionDisplay<'a> {
    option: PlanningOption,
    catalog: &'a GroupCatalog,
}

impl fmt::Display for OptionDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, index) in self.option.groups.indices().enumerate() {
            if n > 0 {
                write!(f, "{GROUP_SEPARATOR}")?;
            }
            match self.catalog.group(index) {
                Some(group) => f.write_str(&group.name)?,
                None => write!(f, "#{index}")?,
            }
        }
        Ok(())
    }
}

/// All 2^k − 1 non-empty options of a catalog with k groups.
///
/// Order: ascending dimension, then ascending bitset value. For groups `base` (3), `arm` (7) and
/// `gripper` (1), declared in that order, that is `gripper` (1), `base` (3), `base+gripper` (4),
/// `arm` (7), `arm+gripper` (8), `base+arm` (10), `base+arm+gripper` (11).
pub fn all_nonempty_options(catalog: &GroupCatalog) -> Result<Vec<PlanningOption>, OptionError> {
    let count = catalog.len();
    if count > MAX_ENUMERATED_GROUPS {
        return Err(OptionError::TooManyGroupsToEnumerate {
            count,
            max: MAX_ENUMERATED_GROUPS,
        });
    }
    let mut options: Vec<PlanningOption> = (1u32..(1u32 << count))
        .map(|bits| PlanningOption {
            groups: GroupSet(bits),
        })
        .collect();
    options.sort_by_key(|o| (o.dim(catalog), o.groups.bits()));
    Ok(options)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::pr2_catalog;

    /// Every option of `catalog` in order, as `name dimension`.
    fn shown(catalog: &GroupCatalog) -> Vec<String> {
        all_nonempty_options(catalog)
            .unwrap()
            .iter()
            .map(|o| format!("{} {}", o.name(catalog), o.dim(catalog)))
            .collect()
    }

    #[test]
    fn pr2_options_are_ordered_by_dimension_then_bits() {
        let catalog = pr2_catalog();
        assert_eq!(
            shown(&catalog),
            [
                "base 3",
                "left_arm 7",
                "right_arm 7",
                "base+left_arm 10",
                "base+right_arm 10",
                "left_arm+right_arm 14",
                "base+left_arm+right_arm 17"
            ]
        );
        assert_eq!(catalog.total_dimension(), 17);
    }

    #[test]
    fn options_of_a_three_group_catalog_are_ordered_as_documented() {
        let catalog = GroupCatalog::new([("base", 3), ("arm", 7), ("gripper", 1)]).unwrap();
        assert_eq!(
            shown(&catalog),
            [
                "gripper 1",
                "base 3",
                "base+gripper 4",
                "arm 7",
                "arm+gripper 8",
                "base+arm 10",
                "base+arm+gripper 11"
            ]
        );
    }

    #[test]
    fn parse_round_trips_and_normalises_order() {
        let catalog = pr2_catalog();
        let option = PlanningOption::parse("right_arm + base", &catalog).unwrap();
        assert_eq!(option.name(&catalog), "base+right_arm");
        assert_eq!(option.dim(&catalog), 10);
        for option in all_nonempty_options(&catalog).unwrap() {
            let text = option.name(&catalog);
            assert_eq!(PlanningOption::parse(&text, &catalog).unwrap(), option);
        }
        let by_names = PlanningOption::from_names(&["left_arm", "base"], &catalog).unwrap();
        assert_eq!(by_names.name(&catalog), "base+left_arm");
    }

    #[test]
    fn parse_errors_name_the_problem() {
        let catalog = pr2_catalog();
        assert_eq!(
            PlanningOption::parse("base+torso", &catalog),
            Err(OptionError::UnknownGroup {
                name: "torso".into(),
                position: 1,
                text: "base+torso".into()
            })
        );
        assert_eq!(
            PlanningOption::parse("base+base", &catalog),
            Err(OptionError::RepeatedGroup {
                name: "base".into(),
                text: "base+base".into()
            })
        );
        assert!(matches!(
            PlanningOption::parse("  ", &catalog),
            Err(OptionError::EmptyOption { .. })
        ));
        assert!(matches!(
            PlanningOption::parse("base+", &catalog),
            Err(OptionError::UnknownGroup { position: 1, .. })
        ));
        let empty: [&str; 0] = [];
        assert!(matches!(
            PlanningOption::from_names(&empty, &catalog),
            Err(OptionError::EmptyOption { .. })
        ));
        let message = PlanningOption::parse("base+torso", &catalog)
            .unwrap_err()
            .to_string();
        assert!(message.contains("torso"), "{message}");
    }

    #[test]
    fn new_option_checks_set_against_catalog() {
        let catalog = pr2_catalog();
        assert!(PlanningOption::new(GroupSet::from_bits(0b101), &catalog).is_ok());
        assert_eq!(
            PlanningOption::new(GroupSet::from_bits(0b1000), &catalog),
            Err(OptionError::GroupOutOfCatalog {
                bits: 0b1000,
                count: 3
            })
        );
        assert!(matches!(
            PlanningOption::new(GroupSet::EMPTY, &catalog),
            Err(OptionError::EmptyOption { .. })
        ));
    }

    #[test]
    fn catalog_validation() {
        let empty: [(&str, usize); 0] = [];
        assert_eq!(GroupCatalog::new(empty), Err(OptionError::EmptyCatalog));
        assert_eq!(
            GroupCatalog::new([("a", 1), ("a", 2)]),
            Err(OptionError::DuplicateGroupName {
                name: "a".into(),
                first: 0,
                second: 1
            })
        );
        assert_eq!(
            GroupCatalog::new([("a", 0)]),
            Err(OptionError::ZeroDimension { name: "a".into() })
        );
        for bad in ["", "a+b", "left arm"] {
            assert_eq!(
                GroupCatalog::new([("ok", 1), (bad, 1)]),
                Err(OptionError::InvalidGroupName {
                    index: 1,
                    name: bad.into()
                })
            );
        }
        let many = (0..33).map(|i| (format!("g{i}"), 1));
        assert_eq!(
            GroupCatalog::new(many),
            Err(OptionError::TooManyGroups { count: 33, max: 32 })
        );
        let seventeen = GroupCatalog::new((0..17).map(|i| (format!("g{i}"), 1))).unwrap();
        assert_eq!(
            all_nonempty_options(&seventeen),
            Err(OptionError::TooManyGroupsToEnumerate { count: 17, max: 16 })
        );
    }

    #[test]
    fn group_set_operations() {
        let a = GroupSet::from_bits(0b011);
        let b = GroupSet::from_bits(0b110);
        assert_eq!(a.union(b).bits(), 0b111);
        assert_eq!(a.intersection(b).bits(), 0b010);
        assert!(GroupSet::from_bits(0b010).is_subset_of(a));
        assert!(!b.is_subset_of(a));
        assert_eq!(a.len(), 2);
        assert_eq!(b.indices().collect::<Vec<_>>(), vec![1, 2]);
        assert_eq!(GroupSet::first_n(32).bits(), u32::MAX);
        assert_eq!(GroupSet::single(32), None);
        assert_eq!(GroupSet::EMPTY.with(4), Some(GroupSet::from_bits(16)));
        assert!(!a.contains(40));
    }
}
