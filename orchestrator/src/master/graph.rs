//! The evaluation order of a communication point, like Simulink's sorted order: a topological
//! order over ports, where each connection is an edge output → input and, inside a component, an
//! edge input → output exists only when ModelStructure says that output depends on that input.
//! A component without direct feedthrough (outputs depend on state only) thus breaks loops; a
//! cycle left over is an algebraic loop, reported with its components and variables.

use crate::system::{Port, ResolvedSystem};
use std::collections::{BTreeSet, HashMap};

/// One step of the evaluation order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    /// Set the input driven by connection `.0` (index into `ResolvedSystem::connections`).
    Input(usize),
    /// Get this output.
    Output(Port),
}

impl Node {
    pub fn component(self, system: &ResolvedSystem) -> usize {
        match self {
            Node::Input(c) => system.connections[c].to.component,
            Node::Output(p) => p.component,
        }
    }
}

/// An algebraic loop: the ports on the cycle, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AlgebraicLoop {
    pub ports: Vec<Port>,
}

impl AlgebraicLoop {
    pub fn describe(&self, system: &ResolvedSystem) -> String {
        let mut indices: Vec<usize> = self.ports.iter().map(|p| p.component).collect();
        indices.sort();
        indices.dedup();
        let components: Vec<&str> = indices
            .iter()
            .map(|&c| system.components[c].name.as_str())
            .collect();
        let mut chain: Vec<String> = self.ports.iter().map(|p| system.port_name(*p)).collect();
        if let Some(first) = chain.first().cloned() {
            chain.push(first);
        }
        format!(
            "algebraic loop between components {}: {} (every output on it depends directly on the input before it; break it with a component without direct feedthrough)",
            components.join(", "),
            chain.join(" -> ")
        )
    }
}

/// The sorted evaluation order of a communication point over the connected inputs (not the
/// initialization-only connections to parameters) and the `outputs` to read (every connection
/// source must be among them).
pub fn sorted_order(system: &ResolvedSystem, outputs: &[Port]) -> Result<Vec<Node>, AlgebraicLoop> {
    let connections: Vec<usize> = (0..system.connections.len())
        .filter(|&c| !system.connections[c].init_only)
        .collect();
    order_over(system, outputs, &connections)
}

/// The sorted evaluation order of the initialization pass: every connection, including those
/// ending at a parameter. Setting a parameter makes the FMU re-initialise, so each of its
/// outputs is taken to depend on it (ModelStructure lists input dependencies only).
pub fn sorted_init_order(
    system: &ResolvedSystem,
    outputs: &[Port],
) -> Result<Vec<Node>, AlgebraicLoop> {
    let connections: Vec<usize> = (0..system.connections.len()).collect();
    order_over(system, outputs, &connections)
}

fn order_over(
    system: &ResolvedSystem,
    outputs: &[Port],
    connections: &[usize],
) -> Result<Vec<Node>, AlgebraicLoop> {
    let mut nodes: Vec<Node> = outputs.iter().map(|p| Node::Output(*p)).collect();
    nodes.extend(connections.iter().map(|&c| Node::Input(c)));
    let index_of_output: HashMap<Port, usize> = outputs
        .iter()
        .enumerate()
        .rev() // the first of duplicates wins, as a search from the start finds it
        .map(|(i, p)| (*p, i))
        .collect();
    let n_components = system.components.len();
    // Output node indices per component, ascending.
    let mut outputs_of: Vec<Vec<usize>> = vec![Vec::new(); n_components];
    for (oi, out) in outputs.iter().enumerate() {
        outputs_of[out.component].push(oi);
    }
    let n_out = outputs.len();
    // successors[i]: nodes that must come after node i.
    let mut successors: Vec<Vec<usize>> = vec![Vec::new(); nodes.len()];
    for (k, &ci) in connections.iter().enumerate() {
        let conn = &system.connections[ci];
        let input_node = n_out + k;
        let source = *index_of_output
            .get(&conn.from)
            .expect("every connection source is an output node");
        successors[source].push(input_node);
        for &oi in &outputs_of[conn.to.component] {
            let out = outputs[oi];
            if conn.init_only || system.depends_on(out.component, out.variable, conn.to.variable) {
                successors[input_node].push(oi);
            }
        }
    }
    let mut in_degree = vec![0usize; nodes.len()];
    for s in &successors {
        for &j in s {
            in_degree[j] += 1;
        }
    }
    let component_of: Vec<usize> = nodes.iter().map(|n| n.component(system)).collect();
    // Per component, its ready nodes by (is an output, index): inputs first, then outputs, each
    // in node order; `busy` holds the components with ready nodes.
    let key = |i: usize| (matches!(nodes[i], Node::Output(_)), i);
    let mut ready: Vec<BTreeSet<(bool, usize)>> = vec![BTreeSet::new(); n_components];
    let mut busy: BTreeSet<usize> = BTreeSet::new();
    for (i, &d) in in_degree.iter().enumerate() {
        if d == 0 {
            ready[component_of[i]].insert(key(i));
            busy.insert(component_of[i]);
        }
    }
    let mut done = vec![false; nodes.len()];
    let mut order = Vec::with_capacity(nodes.len());
    let mut current: Option<usize> = None;
    while order.len() < nodes.len() {
        // Keep working on the current component (inputs first, then outputs) so its calls batch;
        // otherwise move on to the first component (SSD order) with ready work.
        let c = match current {
            Some(c) if !ready[c].is_empty() => c,
            _ => match busy.first() {
                Some(&c) => c,
                None => return Err(find_cycle(system, &nodes, &successors, &done)),
            },
        };
        let (_, i) = ready[c]
            .pop_first()
            .expect("a busy component has ready nodes");
        if ready[c].is_empty() {
            busy.remove(&c);
        }
        done[i] = true;
        current = Some(c);
        order.push(nodes[i]);
        for &j in &successors[i] {
            in_degree[j] -= 1;
            if in_degree[j] == 0 {
                ready[component_of[j]].insert(key(j));
                busy.insert(component_of[j]);
            }
        }
    }
    Ok(order)
}

fn find_cycle(
    system: &ResolvedSystem,
    nodes: &[Node],
    successors: &[Vec<usize>],
    done: &[bool],
) -> AlgebraicLoop {
    // Every remaining node still has a remaining predecessor (its in-degree is not zero), so
    // walking backwards through remaining predecessors must revisit a node: that closes a cycle.
    let mut predecessors: Vec<Vec<usize>> = vec![Vec::new(); nodes.len()];
    for (i, s) in successors.iter().enumerate() {
        for &j in s {
            predecessors[j].push(i);
        }
    }
    let start = (0..nodes.len())
        .find(|&i| !done[i])
        .expect("a node remains");
    let mut path = vec![start];
    let mut seen = vec![usize::MAX; nodes.len()];
    seen[start] = 0;
    loop {
        let last = *path.last().expect("non-empty");
        let prev = *predecessors[last]
            .iter()
            .find(|&&j| !done[j])
            .expect("remaining nodes have remaining predecessors");
        if seen[prev] != usize::MAX {
            let mut cycle: Vec<usize> = path[seen[prev]..].to_vec();
            cycle.reverse();
            // Start the report at the first component's output, so the message is stable.
            let first_output = cycle
                .iter()
                .enumerate()
                .filter_map(|(k, &i)| match nodes[i] {
                    Node::Output(p) => Some((p, k)),
                    Node::Input(_) => None,
                })
                .min();
            if let Some((_, k)) = first_output {
                cycle.rotate_left(k);
            }
            let ports = cycle
                .iter()
                .map(|&i| match nodes[i] {
                    Node::Output(p) => p,
                    Node::Input(c) => system.connections[c].to,
                })
                .collect();
            return AlgebraicLoop { ports };
        }
        seen[prev] = path.len();
        path.push(prev);
    }
}
