//! [`SkeletonBuilder`]: validates joint definitions once and lays out the runtime skeleton.

use glam::{DAffine3, DVec3};

use super::name_index::NameIndex;
use super::{
    Effector, EffectorId, Joint, JointDef, JointId, JointKind, Skeleton, SkeletonError, SwingTwist,
    validate_name,
};

/// A joint handle valid only for the builder that returned it (the built skeleton reorders
/// joints depth-first; look joints up by name or use [`Skeleton::find`] afterwards).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct DraftId(usize);

#[derive(Debug, Clone)]
struct Draft {
    def: JointDef,
    parent: Option<usize>,
    children: Vec<usize>,
}

/// Collects joint definitions, checking each as it is added, then builds an immutable
/// [`Skeleton`] in depth-first order as declared (each joint's children in the order they were
/// added).
///
/// ```
/// use glam::DVec3;
/// use kinema::skeleton::{JointDef, JointKind, SkeletonBuilder};
/// let mut b = SkeletonBuilder::new("arm");
/// let root = b.add_root("base", DVec3::ZERO).unwrap();
/// let elbow = b.add_joint(root, JointDef::new("elbow", JointKind::Hinge { axis: DVec3::X }, DVec3::Y)).unwrap();
/// b.add_effector(elbow, "hand", DVec3::new(0.0, 0.3, 0.0)).unwrap();
/// let skeleton = b.build().unwrap();
/// assert_eq!(skeleton.q_len(), 7);
/// ```
#[derive(Debug, Clone)]
pub struct SkeletonBuilder {
    name: String,
    drafts: Vec<Draft>,
    effectors: Vec<(usize, String, DVec3)>,
    /// Every name so far, joints and effectors, over the names the drafts hold.
    names: NameIndex<Named>,
}

/// A named thing of a builder: a joint draft or an effector, by position.
#[derive(Debug, Clone, Copy)]
enum Named {
    Draft(usize),
    Effector(usize),
}

fn name_in<'a>(drafts: &'a [Draft], effectors: &'a [(usize, String, DVec3)], n: Named) -> &'a str {
    match n {
        Named::Draft(i) => drafts.get(i).map_or("", |d| d.def.name.as_str()),
        Named::Effector(i) => effectors.get(i).map_or("", |e| e.1.as_str()),
    }
}

impl SkeletonBuilder {
    /// An empty builder for the skeleton `name`.
    #[must_use]
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            drafts: Vec::new(),
            effectors: Vec::new(),
            names: NameIndex::default(),
        }
    }

    /// The skeleton's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of joints added so far.
    #[must_use]
    pub fn joint_count(&self) -> usize {
        self.drafts.len()
    }

    /// Adds the root: a 6-DOF joint at `offset` (its rest position in the world).
    ///
    /// # Errors
    /// A second root, an invalid or duplicate name, a non-finite offset.
    pub fn add_root(
        &mut self,
        name: impl Into<String>,
        offset: DVec3,
    ) -> Result<DraftId, SkeletonError> {
        self.add_root_def(JointDef::new(name, JointKind::Root, offset))
    }

    /// Adds the root from a full definition (rest orientation included). Its kind must be
    /// [`JointKind::Root`]; limits are not allowed on it.
    ///
    /// # Errors
    /// As [`add_root`](Self::add_root), plus [`SkeletonError::LimitCount`].
    pub fn add_root_def(&mut self, def: JointDef) -> Result<DraftId, SkeletonError> {
        if let Some(existing) = self.drafts.first() {
            return Err(SkeletonError::SecondRoot {
                skeleton: self.name.clone(),
                existing: existing.def.name.clone(),
                name: def.name,
            });
        }
        let def = JointDef {
            kind: JointKind::Root,
            ..def
        };
        self.push(def, None)
    }

    /// Adds a joint below `parent`.
    ///
    /// # Errors
    /// One variant per invalid definition: name ([`SkeletonError::InvalidName`],
    /// [`SkeletonError::DuplicateName`]), axes ([`SkeletonError::ZeroAxis`],
    /// [`SkeletonError::NotPerpendicular`], [`SkeletonError::AxisCount`]), limits
    /// ([`SkeletonError::LimitOrder`], [`SkeletonError::LimitCount`]), numbers
    /// ([`SkeletonError::NonFinite`], [`SkeletonError::ZeroRotation`]), a root kind below the
    /// root, or an unknown parent handle.
    pub fn add_joint(&mut self, parent: DraftId, def: JointDef) -> Result<DraftId, SkeletonError> {
        if parent.0 >= self.drafts.len() {
            return Err(SkeletonError::UnknownParent { index: parent.0 });
        }
        if def.kind == JointKind::Root {
            return Err(SkeletonError::RootKindBelowRoot { joint: def.name });
        }
        self.push(def, Some(parent.0))
    }

    /// Adds an effector: a named point fixed to `joint` at `offset` (in the joint's frame).
    ///
    /// # Errors
    /// An invalid or duplicate name, a non-finite offset, an unknown joint handle.
    pub fn add_effector(
        &mut self,
        joint: DraftId,
        name: impl Into<String>,
        offset: DVec3,
    ) -> Result<(), SkeletonError> {
        let name = name.into();
        if joint.0 >= self.drafts.len() {
            return Err(SkeletonError::UnknownParent { index: joint.0 });
        }
        self.check_name(&name)?;
        if !offset.is_finite() {
            return Err(SkeletonError::NonFinite {
                joint: name,
                what: "the offset",
            });
        }
        self.effectors.push((joint.0, name, offset));
        let named = Named::Effector(self.effectors.len() - 1);
        self.names
            .insert(named, |n| name_in(&self.drafts, &self.effectors, n));
        Ok(())
    }

    /// Checks a new name: valid and not taken.
    fn check_name(&self, name: &str) -> Result<(), SkeletonError> {
        validate_name(name).map_err(|reason| SkeletonError::InvalidName {
            name: name.into(),
            reason,
        })?;
        let taken = self
            .names
            .find(name, |n| name_in(&self.drafts, &self.effectors, n));
        if taken.is_some() {
            return Err(SkeletonError::DuplicateName { name: name.into() });
        }
        Ok(())
    }

    fn push(&mut self, mut def: JointDef, parent: Option<usize>) -> Result<DraftId, SkeletonError> {
        self.check_name(&def.name)?;
        // The errors below own the name; the draft takes it otherwise.
        let name = std::mem::take(&mut def.name);
        if !def.offset.is_finite() {
            return Err(SkeletonError::NonFinite {
                joint: name,
                what: "the offset",
            });
        }
        if !def.rest.is_finite() {
            return Err(SkeletonError::NonFinite {
                joint: name,
                what: "the rest orientation",
            });
        }
        let len = def.rest.length();
        if len < 1e-12 {
            return Err(SkeletonError::ZeroRotation { joint: name });
        }
        def.rest /= len;
        def.kind = def.kind.validated(&name)?;
        let limited = if def.kind.has_rotation() {
            0
        } else {
            def.kind.coord_count()
        };
        if def.limits.len() > limited {
            return Err(SkeletonError::LimitCount {
                joint: name,
                given: def.limits.len(),
                dof: limited,
            });
        }
        for (index, limit) in def.limits.iter().enumerate() {
            if let Some(l) = limit {
                if !l.lo.is_finite() || !l.hi.is_finite() {
                    return Err(SkeletonError::NonFinite {
                        joint: name,
                        what: "a limit",
                    });
                }
                if l.lo > l.hi {
                    return Err(SkeletonError::LimitOrder {
                        joint: name,
                        index: index + 1,
                        lo: l.lo,
                        hi: l.hi,
                    });
                }
            }
        }
        if let Some(st) = def.swing_twist {
            check_swing_twist(&def.kind, st).map_err(|why| SkeletonError::SwingTwist {
                joint: name.clone(),
                why,
            })?;
        }
        def.name = name;
        let id = self.drafts.len();
        self.drafts.push(Draft {
            def,
            parent,
            children: Vec::new(),
        });
        self.names.insert(Named::Draft(id), |n| {
            name_in(&self.drafts, &self.effectors, n)
        });
        if let Some(p) = parent {
            self.drafts[p].children.push(id);
        }
        Ok(DraftId(id))
    }

    /// Builds the runtime skeleton: depth-first order as declared (iterative, so a chain
    /// thousands of joints deep is fine), coordinate and `q` offsets, name index.
    ///
    /// # Errors
    /// [`SkeletonError::NoRoot`] when nothing was added.
    pub fn build(self) -> Result<Skeleton, SkeletonError> {
        if self.drafts.is_empty() {
            return Err(SkeletonError::NoRoot {
                skeleton: self.name,
            });
        }
        // Pre-order DFS with an explicit stack; children pushed in reverse to pop in order.
        let mut order = Vec::with_capacity(self.drafts.len());
        let mut new_index = vec![usize::MAX; self.drafts.len()];
        let mut depth_of = vec![0usize; self.drafts.len()];
        let mut stack = vec![0usize];
        while let Some(d) = stack.pop() {
            new_index[d] = order.len();
            order.push(d);
            for &c in self.drafts[d].children.iter().rev() {
                depth_of[c] = depth_of[d] + 1;
                stack.push(c);
            }
        }
        let mut joints = Vec::with_capacity(order.len());
        let (mut coord, mut rot, mut q) = (0usize, 0usize, 0usize);
        let mut drafts = self.drafts;
        for &d in &order {
            let name = std::mem::take(&mut drafts[d].def.name);
            let draft = &drafts[d];
            let def = &draft.def;
            let mut limits = [None; 3];
            for (dst, src) in limits.iter_mut().zip(&def.limits) {
                *dst = *src;
            }
            let rot_slot = def.kind.has_rotation().then(|| {
                rot += 1;
                rot - 1
            });
            joints.push(Joint {
                name,
                parent: draft.parent.map(|p| JointId::from_index(new_index[p])),
                kind: def.kind,
                offset: def.offset,
                rest: def.rest,
                limits,
                swing_twist: def.swing_twist.filter(SwingTwist::is_limiting),
                pre: DAffine3::from_rotation_translation(def.rest, def.offset),
                pre_is_translation: def.rest == glam::DQuat::IDENTITY,
                coord_start: coord,
                rot_slot,
                q_start: q,
                depth: depth_of[d],
            });
            coord += def.kind.coord_count();
            q += def.kind.dof();
        }
        let effectors = self
            .effectors
            .into_iter()
            .map(|(j, name, offset)| Effector {
                name,
                joint: JointId::from_index(new_index[j]),
                offset,
            })
            .collect();
        Ok(Skeleton::from_parts(
            self.name, joints, effectors, coord, rot, q,
        ))
    }
}

impl Skeleton {
    /// The id of the `index`-th effector (as returned by [`Skeleton::effectors`]).
    #[must_use]
    pub fn effector_id(&self, index: usize) -> Option<EffectorId> {
        (index < self.effectors().len()).then(|| EffectorId::from_index(index))
    }
}

/// Why swing-twist limits `st` do not fit a joint of `kind`, if they do not.
fn check_swing_twist(kind: &JointKind, st: SwingTwist) -> Result<(), &'static str> {
    use std::f64::consts::PI;
    if !matches!(kind, JointKind::Free) {
        return Err("only a free joint takes a swing cone and a twist range");
    }
    if let Some((a, b)) = st.swing
        && !((0.0..=PI).contains(&a) && (0.0..=PI).contains(&b))
    {
        return Err("a swing half-angle must lie in [0, π]");
    }
    if let Some(t) = st.twist
        && !(t.lo.is_finite() && t.hi.is_finite() && -PI <= t.lo && t.lo <= t.hi && t.hi <= PI)
    {
        return Err("the twist range must be a non-empty range within [-π, π]");
    }
    Ok(())
}
