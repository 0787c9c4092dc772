//! Generates the value-reference constants from modelDescriptions/JointController.xml.
fn main() {
    fmi2_export::codegen::generate("JointController");
}
