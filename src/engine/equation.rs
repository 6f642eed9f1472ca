//! `*Equation`: linear multi-point constraints sum_i c_i u_i = 0, by elimination.
//!
//! Each equation eliminates its first dof (ABAQUS's rule): u_s = sum_j w_j u_j with
//! w_j = -c_j / c_1. Chains (a term that another equation eliminates) are resolved here,
//! once, so every dependent dof is a combination of independent dofs only.
//!
//! Explicit integration, as for ties (`tie.rs`): the dependent dof's net force is handed to
//! its independent dofs by the weights (its damping force with it), its mass is lumped on
//! them by the row sum of W^T m_s W (w_j (sum_k w_k) m_s: exact for a one-term equation
//! u_s = w u_j, which gives w^2 m_s), the independent dofs are integrated with that mass,
//! and the dependent dof takes the combination of their velocities and accelerations. The
//! kinetic energy, counted node by node with each node's own mass, is then the constrained
//! system's. `*Frequency` uses the same elimination (dependent dofs are not unknowns) and
//! the same lumped mass.
//!
//! What railfe refuses, with the equation's line: a dependent dof that a boundary
//! condition prescribes (ABAQUS refuses it too), that belongs to a rigid body or a tie
//! slave; a term on a rigid-body member or a tie slave (constrain the reference or master
//! node); an equation whose chain comes back to its own dof.

use crate::error::DeckError;
use crate::model::Model;

/// The model's equations, resolved to independent dofs. Dofs are 0..6 (0-2
/// translations, 3-5 rotations).
#[derive(Clone, Debug, Default)]
pub struct EquationSet {
    /// Dependent (node, dof), in deck order.
    pub dependent: Vec<(u32, u8)>,
    /// For each dependent dof: (independent node, dof, weight).
    pub terms: Vec<Vec<(u32, u8, f64)>>,
    /// Independent dofs that receive dependents' mass and force.
    pub masters: Vec<(u32, u8)>,
    /// For each master: (dependent index, w_j sum_k w_k), the share of that dependent's
    /// mass lumped on it.
    pub shares: Vec<Vec<(u32, f64)>>,
    /// 6 * node + dof -> index into `masters` (empty without equations).
    master_of_dof: Vec<Option<u32>>,
    /// 6 * node + dof -> index into `dependent` (empty without equations).
    dependent_of_dof: Vec<Option<u32>>,
}

impl EquationSet {
    pub fn is_empty(&self) -> bool {
        self.dependent.is_empty()
    }

    /// Resolve the model's equations. `member(n)`: the node moves with a rigid body (as a
    /// member, not its reference node) or is a tie slave, with the reason for messages.
    pub fn build(
        model: &Model,
        member: impl Fn(usize) -> Option<&'static str>,
    ) -> Result<EquationSet, DeckError> {
        let mut set = EquationSet::default();
        if model.equations.is_empty() {
            return Ok(set);
        }
        let n_nodes = model.nodes.len();
        let fail = |eq: &crate::model::Equation, msg: String| {
            DeckError::new(eq.origin.clone(), Some("*Equation"), msg)
        };
        let mut eliminated: Vec<Option<usize>> = vec![None; 6 * n_nodes];
        for (k, eq) in model.equations.iter().enumerate() {
            let first = eq.terms[0];
            eliminated[6 * first.node + (first.dof - 1) as usize] = Some(k);
        }
        // Prescribed dofs, at model level or in any step.
        let mut prescribed = vec![false; 6 * n_nodes];
        for b in model
            .boundaries
            .iter()
            .chain(model.steps.iter().flat_map(|s| &s.boundaries))
        {
            for &n in &b.nodes {
                for d in b.first_dof..=b.last_dof {
                    prescribed[6 * n + (d - 1) as usize] = true;
                }
            }
        }
        let dof_name = |n: usize, d: usize| format!("node {} dof {}", model.node_name(n), d + 1);
        for eq in &model.equations {
            let first = eq.terms[0];
            let (s, sd) = (first.node, (first.dof - 1) as usize);
            if prescribed[6 * s + sd] {
                return Err(fail(
                    eq,
                    format!(
                        "{} is eliminated by the equation and also prescribed by a *Boundary: prescribe one of the other dofs of the equation instead",
                        dof_name(s, sd)
                    ),
                ));
            }
            for t in &eq.terms {
                if let Some(why) = member(t.node) {
                    return Err(fail(
                        eq,
                        format!(
                            "{} {why}: an equation may not act on it (constrain the reference or master node)",
                            dof_name(t.node, (t.dof - 1) as usize)
                        ),
                    ));
                }
            }
            // Resolve: expand every term that another equation eliminates.
            let mut out: Vec<(usize, f64)> = Vec::new();
            let mut todo: Vec<(usize, f64, usize)> = eq.terms[1..]
                .iter()
                .map(|t| {
                    (
                        6 * t.node + (t.dof - 1) as usize,
                        -t.coefficient / first.coefficient,
                        0,
                    )
                })
                .collect();
            while let Some((dof, w, depth)) = todo.pop() {
                if dof == 6 * s + sd || depth > model.equations.len() {
                    return Err(fail(
                        eq,
                        format!(
                            "the equations that eliminate {} depend on it again (a cycle): each eliminated dof must be expressible by independent ones",
                            dof_name(s, sd)
                        ),
                    ));
                }
                match eliminated[dof] {
                    Some(k) => {
                        let other = &model.equations[k];
                        let c1 = other.terms[0].coefficient;
                        for t in &other.terms[1..] {
                            todo.push((
                                6 * t.node + (t.dof - 1) as usize,
                                w * (-t.coefficient / c1),
                                depth + 1,
                            ));
                        }
                    }
                    None => match out.iter_mut().find(|(d, _)| *d == dof) {
                        Some(x) => x.1 += w,
                        None => out.push((dof, w)),
                    },
                }
            }
            out.retain(|&(_, w)| w != 0.0);
            out.sort_by_key(|&(d, _)| d);
            set.dependent.push((s as u32, sd as u8));
            set.terms.push(
                out.iter()
                    .map(|&(d, w)| ((d / 6) as u32, (d % 6) as u8, w))
                    .collect(),
            );
        }
        set.master_of_dof = vec![None; 6 * n_nodes];
        set.dependent_of_dof = vec![None; 6 * n_nodes];
        for (i, &(n, d)) in set.dependent.iter().enumerate() {
            set.dependent_of_dof[6 * n as usize + d as usize] = Some(i as u32);
        }
        for (i, terms) in set.terms.iter().enumerate() {
            let sum: f64 = terms.iter().map(|t| t.2).sum();
            for &(n, d, w) in terms {
                let key = 6 * n as usize + d as usize;
                let m = match set.master_of_dof[key] {
                    Some(m) => m as usize,
                    None => {
                        set.masters.push((n, d));
                        set.shares.push(Vec::new());
                        set.master_of_dof[key] = Some((set.masters.len() - 1) as u32);
                        set.masters.len() - 1
                    }
                };
                set.shares[m].push((i as u32, w * sum));
            }
        }
        Ok(set)
    }

    /// The index into `masters` of a dof, if dependents hand it mass and force.
    pub fn master(&self, node: usize, dof: usize) -> Option<usize> {
        self.master_of_dof
            .get(6 * node + dof)
            .copied()
            .flatten()
            .map(|m| m as usize)
    }

    /// The index into `dependent` of a dof, if an equation eliminates it.
    pub fn dependent_index(&self, node: usize, dof: usize) -> Option<usize> {
        self.dependent_of_dof
            .get(6 * node + dof)
            .copied()
            .flatten()
            .map(|m| m as usize)
    }

    /// The own mass (translation) or rotary inertia (rotation) of a dof.
    pub fn own_mass(mass: &[f64], inertia: &[[f64; 3]], node: usize, dof: usize) -> f64 {
        if dof < 3 {
            mass[node]
        } else {
            inertia[node][dof - 3]
        }
    }

    /// The mass a master dof is integrated with: its own and its dependents' shares.
    pub fn master_mass(&self, m: usize, mass: &[f64], inertia: &[[f64; 3]]) -> f64 {
        let (n, d) = self.masters[m];
        let mut total = Self::own_mass(mass, inertia, n as usize, d as usize);
        for &(i, share) in &self.shares[m] {
            let (s, sd) = self.dependent[i as usize];
            total += share * Self::own_mass(mass, inertia, s as usize, sd as usize);
        }
        total
    }

    /// The mass a dof presents to a connector or a stable-increment estimate: a master's
    /// integration mass, a one-term dependent's master mass over w^2 (the system it moves
    /// with), otherwise its own.
    pub fn effective_mass(
        &self,
        node: usize,
        dof: usize,
        mass: &[f64],
        inertia: &[[f64; 3]],
    ) -> f64 {
        if let Some(m) = self.master(node, dof) {
            return self.master_mass(m, mass, inertia);
        }
        if let Some(i) = self.dependent_index(node, dof) {
            if let [(n, d, w)] = self.terms[i][..] {
                if let Some(m) = self.master(n as usize, d as usize) {
                    return self.master_mass(m, mass, inertia) / (w * w);
                }
            }
        }
        Self::own_mass(mass, inertia, node, dof)
    }

    /// Hand every dependent dof's net force, its damping force -alpha m v included
    /// (`damping(node, dof)`), to its masters through the internal force, as ties do:
    /// f_int[s] = f_ext[s] - damping, f_int[j] -= w_j (f_ext[s] - f_int[s] - damping).
    pub fn transfer_force(
        &self,
        f_ext: &[[f64; 3]],
        f_int: &mut [[f64; 3]],
        m_ext: &[[f64; 3]],
        m_int: &mut [[f64; 3]],
        damping: impl Fn(usize, usize) -> f64,
    ) {
        for (i, &(s, sd)) in self.dependent.iter().enumerate() {
            let (s, sd) = (s as usize, sd as usize);
            let c = damping(s, sd);
            let net = if sd < 3 {
                let net = f_ext[s][sd] - f_int[s][sd] - c;
                f_int[s][sd] = f_ext[s][sd] - c;
                net
            } else {
                let net = m_ext[s][sd - 3] - m_int[s][sd - 3] - c;
                m_int[s][sd - 3] = m_ext[s][sd - 3] - c;
                net
            };
            for &(n, d, w) in &self.terms[i] {
                let (n, d) = (n as usize, d as usize);
                if d < 3 {
                    f_int[n][d] -= w * net;
                } else {
                    m_int[n][d - 3] -= w * net;
                }
            }
        }
    }

    /// Dependent velocities and accelerations from their masters'.
    pub fn interpolate(
        &self,
        v: &mut [[f64; 3]],
        a: &mut [[f64; 3]],
        vr: &mut [[f64; 3]],
        ar: &mut [[f64; 3]],
    ) {
        for (i, &(s, sd)) in self.dependent.iter().enumerate() {
            let (mut vs, mut as_) = (0.0, 0.0);
            for &(n, d, w) in &self.terms[i] {
                let (n, d) = (n as usize, d as usize);
                let (vm, am) = if d < 3 {
                    (v[n][d], a[n][d])
                } else {
                    (vr[n][d - 3], ar[n][d - 3])
                };
                vs += w * vm;
                as_ += w * am;
            }
            let (s, sd) = (s as usize, sd as usize);
            if sd < 3 {
                v[s][sd] = vs;
                a[s][sd] = as_;
            } else {
                vr[s][sd - 3] = vs;
                ar[s][sd - 3] = as_;
            }
        }
    }
}
