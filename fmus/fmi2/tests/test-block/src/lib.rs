//! Test block for the export layer: y = gain·u + offset (direct feedthrough), x = ∫u[1] dt
//! (state, no feedthrough), a step counter, a resource-file probe and failure injection.

use fmi2_export::{
    Block, BlockError, BlockResult, Context, StateReader, StateWriter, StepOutcome, Variables,
    export_fmi2,
};

mod model {
    fmi2_export::include_model!();
}
use model::vr;

#[derive(Clone)]
pub struct TestBlock {
    /// ∫ u[1] dt since the start (m·s).
    integral_m_s: f64,
    steps: i32,
    gain: f64,
    resource_found: bool,
}

impl Block for TestBlock {
    fn instantiate(_ctx: &Context<'_>) -> BlockResult<Self> {
        Ok(TestBlock {
            integral_m_s: 0.0,
            steps: 0,
            gain: 0.0,
            resource_found: false,
        })
    }

    fn initialize(&mut self, vars: &mut Variables, ctx: &Context<'_>) -> BlockResult<()> {
        self.gain = vars.real(vr::GAIN);
        let file = vars.string(vr::RESOURCE_FILE);
        self.resource_found = ctx
            .resources_dir
            .is_some_and(|dir| dir.join(file).is_file());
        if vars.boolean(vr::REQUIRE_RESOURCE) && !self.resource_found {
            return Err(BlockError::new(format!(
                "resource '{file}' not found in {:?}",
                ctx.resources_dir
            )));
        }
        Ok(())
    }

    fn calculate_outputs(
        &mut self,
        vars: &mut Variables,
        _time_s: f64,
        _ctx: &Context<'_>,
    ) -> BlockResult<()> {
        let u = vars.reals(&vr::U);
        let offset = vars.real(vr::OFFSET);
        vars.set_reals(&vr::Y, &u.map(|ui| self.gain * ui + offset));
        vars.set_real(vr::X, self.integral_m_s);
        vars.set_integer(vr::STEPS, self.steps);
        vars.set_boolean(vr::RESOURCE_FOUND, self.resource_found);
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut Variables,
        _time_s: f64,
        step_s: f64,
        _ctx: &Context<'_>,
    ) -> BlockResult<StepOutcome> {
        self.steps += 1;
        if self.steps == vars.integer(vr::PANIC_AT_STEP) {
            panic!("injected panic at step {}", self.steps);
        }
        if self.steps == vars.integer(vr::FAIL_AT_STEP) {
            return Err(BlockError::new(format!(
                "injected failure at step {}",
                self.steps
            )));
        }
        self.integral_m_s += vars.real(vr::U[0]) * step_s;
        Ok(StepOutcome::Continue)
    }

    fn save_state(&self, out: &mut StateWriter<'_>) {
        out.f64(self.integral_m_s);
        out.i32(self.steps);
    }

    fn load_state(&mut self, input: &mut StateReader<'_>) -> BlockResult<()> {
        self.integral_m_s = input.f64()?;
        self.steps = input.i32()?;
        Ok(())
    }
}

export_fmi2!(TestBlock, model::MODEL);
