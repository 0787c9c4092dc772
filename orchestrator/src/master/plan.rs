//! The execution plan of a run: value-reference arrays, preallocated value buffers and the list
//! of set/get operations per communication point, built once so the per-step loop allocates
//! nothing.

use super::graph::{AlgebraicLoop, Node, sorted_init_order, sorted_order};
use crate::fmu::Causality;
use crate::system::{Port, ResolvedSystem};
use crate::units::Affine;
use crate::value::{ScalarType, Value};
use std::collections::HashMap;
use std::ops::Range;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// Gauss-Seidel in sorted (dependency) order: feedthrough chains see this step's values.
    Sorted,
    /// Plain Jacobi as libcosim's fixed-step algorithm: one step of delay on every connection.
    Jacobi,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpKind {
    /// Compute the inputs from their sources' current outputs and set them.
    Set,
    /// Get outputs into the output buffers.
    Get,
}

/// One batched call group on one component; ranges index the plan's typed arrays.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Op {
    pub kind: OpKind,
    pub component: usize,
    pub real: Range<usize>,
    pub integer: Range<usize>,
    pub boolean: Range<usize>,
    /// String outputs (Get ops only: String connections are refused), read for recording.
    pub string: Range<usize>,
}

/// Connected inputs of one type: target value references, source slots in the output buffer.
#[derive(Debug, Clone, Default)]
pub struct InputArrays {
    pub vr: Vec<u32>,
    pub source: Vec<usize>,
    /// Unit conversion + LinearTransformation (Real inputs only; identity otherwise).
    pub map: Vec<Affine>,
}

/// A recorded signal: its column name, unit and where its value lives.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// `component.variable`
    pub name: String,
    pub unit: Option<String>,
    pub ty: ScalarType,
    /// Index into the output buffer of its type.
    pub slot: usize,
}

#[derive(Debug, Clone)]
pub struct Plan {
    pub algorithm: Algorithm,
    pub component_names: Vec<String>,
    /// The evaluation order the ops were built from (for `info`).
    pub order: Vec<Node>,
    /// Per communication point, in order (Sorted), or all Get ops then all Set ops (Jacobi).
    pub ops: Vec<Op>,
    /// Extra gets of recorded variables that are not outputs, done just before recording.
    pub record_ops: Vec<Op>,
    pub real_out_vr: Vec<u32>,
    pub integer_out_vr: Vec<u32>,
    pub boolean_out_vr: Vec<u32>,
    pub string_out_vr: Vec<u32>,
    pub real_in: InputArrays,
    pub integer_in: InputArrays,
    pub boolean_in: InputArrays,
    pub columns: Vec<Column>,
    /// (component, value reference, value) set before initialization.
    pub bindings: Vec<(usize, u32, Value)>,
    /// Per component: the value reference of its Boolean output `stopped`, if it has one (read
    /// when the component asks to end the run: true = it stopped short of its task).
    pub stopped_flags: Vec<Option<u32>>,
    /// Per component, the value reference of a String output named `stop_reason`, read with
    /// `stopped` when it ends the run (the why of the stop, for the end message).
    pub stop_reasons: Vec<Option<u32>>,
    /// Per component, the value reference of a String output named `summary`, read when it
    /// ends the run (its figures of the run, for the end message).
    pub summaries: Vec<Option<u32>>,
    /// The initialization pass when connections end at parameters: its own order (those
    /// connections included), ops and arrays, used with buffers of its own in initialization
    /// mode only. `None`: the initialization pass uses this plan's ops.
    pub init: Option<Box<Plan>>,
}

/// The values of one run; sized by the plan, reused for every step.
#[derive(Debug, Clone, Default)]
pub struct Buffers {
    pub real_out: Vec<f64>,
    pub integer_out: Vec<i32>,
    pub boolean_out: Vec<i32>,
    /// String outputs; each keeps its capacity from step to step (no allocation once the
    /// longest value has been seen).
    pub string_out: Vec<String>,
    pub real_in: Vec<f64>,
    pub integer_in: Vec<i32>,
    pub boolean_in: Vec<i32>,
}

impl Plan {
    pub fn buffers(&self) -> Buffers {
        Buffers {
            real_out: vec![0.0; self.real_out_vr.len()],
            integer_out: vec![0; self.integer_out_vr.len()],
            boolean_out: vec![0; self.boolean_out_vr.len()],
            string_out: vec![String::with_capacity(256); self.string_out_vr.len()],
            real_in: vec![0.0; self.real_in.vr.len()],
            integer_in: vec![0; self.integer_in.vr.len()],
            boolean_in: vec![0; self.boolean_in.vr.len()],
        }
    }
}

#[derive(Default)]
struct Builder {
    real_out_vr: Vec<u32>,
    integer_out_vr: Vec<u32>,
    boolean_out_vr: Vec<u32>,
    string_out_vr: Vec<u32>,
    real_in: InputArrays,
    integer_in: InputArrays,
    boolean_in: InputArrays,
    /// Output port -> (type class, slot).
    slots: HashMap<Port, (ScalarType, usize)>,
}

fn class(ty: ScalarType) -> ScalarType {
    match ty {
        ScalarType::Enumeration => ScalarType::Integer,
        other => other,
    }
}

impl Builder {
    /// Batches consecutive nodes of one component and kind into ops.
    fn ops(&mut self, system: &ResolvedSystem, order: &[Node]) -> Vec<Op> {
        let mut ops = Vec::new();
        let mut i = 0;
        while i < order.len() {
            let component = order[i].component(system);
            let is_input = matches!(order[i], Node::Input(_));
            let mut j = i;
            while j < order.len()
                && order[j].component(system) == component
                && matches!(order[j], Node::Input(_)) == is_input
            {
                j += 1;
            }
            if is_input {
                let conns: Vec<usize> = order[i..j]
                    .iter()
                    .filter_map(|n| match n {
                        Node::Input(c) => Some(*c),
                        Node::Output(_) => None,
                    })
                    .collect();
                ops.push(self.set_op(system, component, &conns));
            } else {
                let ports: Vec<Port> = order[i..j]
                    .iter()
                    .filter_map(|n| match n {
                        Node::Output(p) => Some(*p),
                        Node::Input(_) => None,
                    })
                    .collect();
                ops.push(self.get_op(system, component, &ports));
            }
            i = j;
        }
        ops
    }

    fn into_plan(
        self,
        algorithm: Algorithm,
        component_names: Vec<String>,
        order: Vec<Node>,
        ops: Vec<Op>,
    ) -> Plan {
        Plan {
            algorithm,
            component_names,
            order,
            ops,
            record_ops: Vec::new(),
            real_out_vr: self.real_out_vr,
            integer_out_vr: self.integer_out_vr,
            boolean_out_vr: self.boolean_out_vr,
            string_out_vr: self.string_out_vr,
            real_in: self.real_in,
            integer_in: self.integer_in,
            boolean_in: self.boolean_in,
            columns: Vec::new(),
            bindings: Vec::new(),
            stopped_flags: Vec::new(),
            stop_reasons: Vec::new(),
            summaries: Vec::new(),
            init: None,
        }
    }

    fn get_op(&mut self, system: &ResolvedSystem, component: usize, ports: &[Port]) -> Op {
        let (r0, i0, b0, s0) = (
            self.real_out_vr.len(),
            self.integer_out_vr.len(),
            self.boolean_out_vr.len(),
            self.string_out_vr.len(),
        );
        for ty in [
            ScalarType::Real,
            ScalarType::Integer,
            ScalarType::Boolean,
            ScalarType::String,
        ] {
            for p in ports
                .iter()
                .filter(|p| class(system.variable(**p).ty) == ty)
            {
                if self.slots.contains_key(p) {
                    continue;
                }
                let vr = system.variable(*p).value_reference;
                let list = match ty {
                    ScalarType::Real => &mut self.real_out_vr,
                    ScalarType::Integer => &mut self.integer_out_vr,
                    ScalarType::String => &mut self.string_out_vr,
                    _ => &mut self.boolean_out_vr,
                };
                self.slots.insert(*p, (ty, list.len()));
                list.push(vr);
            }
        }
        Op {
            kind: OpKind::Get,
            component,
            real: r0..self.real_out_vr.len(),
            integer: i0..self.integer_out_vr.len(),
            boolean: b0..self.boolean_out_vr.len(),
            string: s0..self.string_out_vr.len(),
        }
    }

    fn set_op(&mut self, system: &ResolvedSystem, component: usize, connections: &[usize]) -> Op {
        let (r0, i0, b0) = (
            self.real_in.vr.len(),
            self.integer_in.vr.len(),
            self.boolean_in.vr.len(),
        );
        for ty in [ScalarType::Real, ScalarType::Integer, ScalarType::Boolean] {
            for &c in connections {
                let conn = &system.connections[c];
                if class(conn.ty) != ty {
                    continue;
                }
                let (_, source) = self.slots[&conn.from];
                let arrays = match ty {
                    ScalarType::Real => &mut self.real_in,
                    ScalarType::Integer => &mut self.integer_in,
                    _ => &mut self.boolean_in,
                };
                arrays.vr.push(system.variable(conn.to).value_reference);
                arrays.source.push(source);
                arrays.map.push(conn.map);
            }
        }
        Op {
            kind: OpKind::Set,
            component,
            real: r0..self.real_in.vr.len(),
            integer: i0..self.integer_in.vr.len(),
            boolean: b0..self.boolean_in.vr.len(),
            string: 0..0,
        }
    }
}

/// Builds the plan; `recorded` are the variables written to the results.
pub fn build(
    system: &ResolvedSystem,
    algorithm: Algorithm,
    recorded: &[Port],
) -> Result<Plan, AlgebraicLoop> {
    let mut outputs: Vec<Port> = system.connections.iter().map(|c| c.from).collect();
    outputs.extend(
        recorded
            .iter()
            .copied()
            .filter(|p| system.variable(*p).causality == Causality::Output),
    );
    outputs.sort();
    outputs.dedup();

    let order = match algorithm {
        Algorithm::Sorted => sorted_order(system, &outputs)?,
        Algorithm::Jacobi => jacobi_order(system, &outputs, false),
    };
    let mut b = Builder::default();
    let ops = b.ops(system, &order);
    // Recorded variables that are not read as outputs get their own slots and gets.
    let mut extra: Vec<Port> = recorded
        .iter()
        .copied()
        .filter(|p| !b.slots.contains_key(p))
        .collect();
    extra.sort();
    extra.dedup();
    let mut record_ops = Vec::new();
    for component in 0..system.components.len() {
        let ports: Vec<Port> = extra
            .iter()
            .copied()
            .filter(|p| p.component == component)
            .collect();
        if !ports.is_empty() {
            record_ops.push(b.get_op(system, component, &ports));
        }
    }

    let columns = recorded
        .iter()
        .map(|p| {
            let (ty, slot) = b.slots[p];
            Column {
                name: system.port_name(*p),
                unit: system.variable(*p).unit.clone(),
                ty,
                slot,
            }
        })
        .collect();
    let bindings = system
        .bindings
        .iter()
        .map(|bd| {
            (
                bd.port.component,
                system.variable(bd.port).value_reference,
                bd.value.clone(),
            )
        })
        .collect();
    let component_names: Vec<String> = system.components.iter().map(|c| c.name.clone()).collect();
    let init = if system.connections.iter().any(|c| c.init_only) {
        let init_order = match algorithm {
            Algorithm::Sorted => sorted_init_order(system, &outputs)?,
            Algorithm::Jacobi => jacobi_order(system, &outputs, true),
        };
        let mut ib = Builder::default();
        let init_ops = ib.ops(system, &init_order);
        Some(Box::new(ib.into_plan(
            algorithm,
            component_names.clone(),
            init_order,
            init_ops,
        )))
    } else {
        None
    };
    let mut plan = b.into_plan(algorithm, component_names, order, ops);
    plan.record_ops = record_ops;
    plan.columns = columns;
    plan.bindings = bindings;
    plan.stopped_flags = (0..system.components.len())
        .map(|c| {
            system
                .model_description(c)
                .variable("stopped")
                .filter(|(_, v)| v.causality == Causality::Output && v.ty == ScalarType::Boolean)
                .map(|(_, v)| v.value_reference)
        })
        .collect();
    let string_outputs = |name: &str| -> Vec<Option<u32>> {
        (0..system.components.len())
            .map(|c| {
                system
                    .model_description(c)
                    .variable(name)
                    .filter(|(_, v)| v.causality == Causality::Output && v.ty == ScalarType::String)
                    .map(|(_, v)| v.value_reference)
            })
            .collect()
    };
    plan.stop_reasons = string_outputs("stop_reason");
    plan.summaries = string_outputs("summary");
    plan.init = init;
    Ok(plan)
}

/// Jacobi: all reads after the step, then all writes, so no order among components matters.
/// `with_init_only`: include the connections to parameters (the initialization passes).
fn jacobi_order(system: &ResolvedSystem, outputs: &[Port], with_init_only: bool) -> Vec<Node> {
    let mut order: Vec<Node> = outputs.iter().map(|p| Node::Output(*p)).collect();
    let mut inputs: Vec<usize> = (0..system.connections.len())
        .filter(|&c| with_init_only || !system.connections[c].init_only)
        .collect();
    inputs.sort_by_key(|&c| system.connections[c].to);
    order.extend(inputs.into_iter().map(Node::Input));
    order
}
