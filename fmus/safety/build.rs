//! Generates the value-reference constants from modelDescriptions/Safety.xml.
fn main() {
    fmi2_export::codegen::generate("Safety");
}
