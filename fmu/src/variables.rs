//! Variable tables: the one description of each model's interface, from which the
//! `modelDescription.xml`, its GUID, the value-reference dispatch and the documentation are made.

/// What a variable is to the importer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A fixed parameter: settable until initialisation ends.
    Parameter,
    /// A continuous input: settable at every communication point.
    Input,
    /// A continuous output, computed by the model.
    Output,
    /// A computed variable that is not an output: a continuous state the model adds for Model
    /// Exchange, or a state derivative `der(…)`.
    Local,
}

impl Causality {
    /// The `causality` attribute.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }

    /// Computed by the model (an output or a local), never set by the importer.
    pub fn is_computed(self) -> bool {
        matches!(self, Causality::Output | Causality::Local)
    }

    /// The `variability` attribute that goes with it.
    pub fn variability(self) -> &'static str {
        match self {
            Causality::Parameter => "fixed",
            Causality::Input | Causality::Output | Causality::Local => "continuous",
        }
    }
}

/// The core's input domain: a settable variable's accepted interval (declared as `min`/`max` in
/// the model description, enforced by the FMU) and unit are those of its [`Quantity`].
pub use suspension::domain::Quantity;

/// `v` as written in errors: exact, short (`0`, `0.001`, `1e6`, `-1e4`).
pub fn fmt_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e4).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A unit with its SI base-unit exponents and one display unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Unit name as used in the `unit` attribute.
    pub name: &'static str,
    /// Exponents of kg, m, s.
    pub base: (i32, i32, i32),
    /// Display unit name.
    pub display: &'static str,
    /// Display value = factor · value.
    pub display_factor: f64,
}

/// Every unit the two models use.
pub const UNITS: [Unit; 10] = [
    Unit {
        name: "m",
        base: (0, 1, 0),
        display: "mm",
        display_factor: 1000.0,
    },
    Unit {
        name: "m/s",
        base: (0, 1, -1),
        display: "mm/s",
        display_factor: 1000.0,
    },
    Unit {
        name: "m/s2",
        base: (0, 1, -2),
        display: "g_n",
        display_factor: 1.0 / 9.80665,
    },
    Unit {
        name: "kg",
        base: (1, 0, 0),
        display: "g",
        display_factor: 1000.0,
    },
    Unit {
        name: "N",
        base: (1, 1, -2),
        display: "kN",
        display_factor: 0.001,
    },
    Unit {
        name: "N/m",
        base: (1, 0, -2),
        display: "N/mm",
        display_factor: 0.001,
    },
    Unit {
        name: "N.s/m",
        base: (1, 0, -1),
        display: "kN.s/m",
        display_factor: 0.001,
    },
    Unit {
        name: "s",
        base: (0, 0, 1),
        display: "ms",
        display_factor: 1000.0,
    },
    // A rate of change of a damping coefficient (the controller's rate limit).
    Unit {
        name: "N.s/m/s",
        base: (1, 0, -2),
        display: "kN.s/m/s",
        display_factor: 0.001,
    },
    // Counts and switches (orifice openings, tyre contact).
    Unit {
        name: "1",
        base: (0, 0, 0),
        display: "1",
        display_factor: 1.0,
    },
];

/// The unit called `name`.
pub fn unit(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}

/// One scalar `Real` variable. Its value reference is its index in [`ModelInfo::variables`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// Name (flat naming convention).
    pub name: &'static str,
    /// Parameter, input or output.
    pub causality: Causality,
    /// Start value (parameters and inputs).
    pub start: Option<f64>,
    /// The core quantity of a parameter or input: its accepted interval and unit (`None` for
    /// outputs, which are computed).
    pub quantity: Option<Quantity>,
    /// Unit name (one of [`UNITS`]; a settable variable's is its quantity's).
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// For outputs: the names of the inputs it depends on directly at a communication point.
    pub depends_on: &'static [&'static str],
    /// For outputs and locals: the names of the continuous states it depends on (Model
    /// Exchange's `ModelStructure`; checked against the Jacobian by a test).
    pub depends_on_states: &'static [&'static str],
    /// For a state derivative `der(s)`: the name of the state `s`.
    pub derivative_of: Option<&'static str>,
    /// The accepted interval `(min, max)` of a settable variable that has no core
    /// [`Quantity`] (`quantity` is then `None`): e.g. the controller's acceleration input
    /// (any finite number, as the core's `Sensors::check` takes it) or its blend α.
    pub range: Option<(f64, f64)>,
    /// An FMI `Integer` (its values whole numbers in [`Variable::range`], read and written
    /// with fmi2GetInteger/fmi2SetInteger) rather than a `Real`.
    pub integer: bool,
}

impl Variable {
    /// A fixed parameter.
    pub const fn parameter(
        name: &'static str,
        start: f64,
        quantity: Quantity,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            causality: Causality::Parameter,
            start: Some(start),
            quantity: Some(quantity),
            unit: quantity.unit(),
            description,
            depends_on: &[],
            depends_on_states: &[],
            derivative_of: None,
            range: None,
            integer: false,
        }
    }

    /// A continuous input.
    pub const fn input(
        name: &'static str,
        start: f64,
        quantity: Quantity,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            causality: Causality::Input,
            start: Some(start),
            quantity: Some(quantity),
            unit: quantity.unit(),
            description,
            depends_on: &[],
            depends_on_states: &[],
            derivative_of: None,
            range: None,
            integer: false,
        }
    }

    /// A continuous output with its direct input dependencies.
    pub const fn output(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        depends_on: &'static [&'static str],
    ) -> Self {
        Self {
            name,
            causality: Causality::Output,
            start: None,
            quantity: None,
            unit,
            description,
            depends_on,
            depends_on_states: &[],
            derivative_of: None,
            range: None,
            integer: false,
        }
    }

    /// A computed local: a continuous state (of Model Exchange) that is not an output.
    pub const fn local(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        Self {
            name,
            causality: Causality::Local,
            start: None,
            quantity: None,
            unit,
            description,
            depends_on: &[],
            depends_on_states: &[],
            derivative_of: None,
            range: None,
            integer: false,
        }
    }

    /// The derivative `der(state)` of continuous state `state` (a local), in `unit`.
    pub const fn derivative(
        name: &'static str,
        state: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            causality: Causality::Local,
            start: None,
            quantity: None,
            unit,
            description,
            depends_on: &[],
            depends_on_states: &[],
            derivative_of: Some(state),
            range: None,
            integer: false,
        }
    }

    /// A fixed `Real` parameter of no core quantity, accepted in `[lo, hi]` (finite ends) in
    /// `unit`.
    pub const fn parameter_in(
        name: &'static str,
        start: f64,
        (lo, hi): (f64, f64),
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        let mut v = Self::local(name, unit, description);
        v.causality = Causality::Parameter;
        v.start = Some(start);
        v.range = Some((lo, hi));
        v
    }

    /// A continuous `Real` input of no core quantity, accepted in `[lo, hi]` in `unit`.
    pub const fn input_in(
        name: &'static str,
        start: f64,
        (lo, hi): (f64, f64),
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        let mut v = Self::parameter_in(name, start, (lo, hi), unit, description);
        v.causality = Causality::Input;
        v
    }

    /// A fixed `Integer` parameter accepted in `lo..=hi` (unit `1`).
    pub const fn integer_parameter(
        name: &'static str,
        start: i32,
        (lo, hi): (i32, i32),
        description: &'static str,
    ) -> Self {
        let mut v =
            Self::parameter_in(name, start as f64, (lo as f64, hi as f64), "1", description);
        v.integer = true;
        v
    }

    /// The same variable depending on continuous `states` (Model Exchange) and, for a
    /// derivative, directly on `inputs`.
    pub const fn on(
        mut self,
        states: &'static [&'static str],
        inputs: &'static [&'static str],
    ) -> Self {
        self.depends_on_states = states;
        if !inputs.is_empty() {
            self.depends_on = inputs;
        }
        self
    }

    /// The `initial` attribute (with its leading space; none for an input).
    pub(crate) fn initial_attribute(&self) -> &'static str {
        match self.causality {
            Causality::Parameter => " initial=\"exact\"",
            Causality::Input => "",
            Causality::Output | Causality::Local => " initial=\"calculated\"",
        }
    }

    /// ` min="…" max="…"`: the core's interval, both ends inclusive as FMI's min and max are
    /// (empty for a computed variable).
    pub(crate) fn range_attributes(&self) -> String {
        self.bounds()
            .map(|(lo, hi)| format!(" min=\"{lo:?}\" max=\"{hi:?}\""))
            .unwrap_or_default()
    }

    /// The declared interval `(min, max)` of a parameter or input.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        self.quantity.map(Quantity::bounds).or(self.range)
    }

    /// The quantity of the variable's time derivative, where the core has one: a displacement
    /// input moves at a [`Quantity::Velocity`].
    pub fn derivative_quantity(&self) -> Option<Quantity> {
        (self.quantity == Some(Quantity::Displacement)).then_some(Quantity::Velocity)
    }

    /// Checks a time derivative `d` of the variable: finite, and in its
    /// [`Variable::derivative_quantity`] if it has one.
    pub fn check_derivative(&self, d: f64) -> Result<(), String> {
        if !d.is_finite() {
            return Err(format!("derivative of `{}` = {d} is not finite", self.name));
        }
        match self.derivative_quantity() {
            Some(q) if !q.contains(d) => {
                let (lo, hi) = q.bounds();
                Err(format!(
                    "derivative of `{}` = {} is outside [{}, {}] {}",
                    self.name,
                    fmt_number(d),
                    fmt_number(lo),
                    fmt_number(hi),
                    q.unit()
                ))
            }
            _ => Ok(()),
        }
    }

    /// Checks `v` against the variable's quantity; the error names the variable, the value and
    /// the interval. Outputs accept nothing (they are not set).
    pub fn check(&self, v: f64) -> Result<(), String> {
        let Some(q) = self.quantity else {
            return self.check_in_range(v);
        };
        if q.contains(v) {
            return Ok(());
        }
        let (lo, hi) = q.bounds();
        Err(
            if let (true, Some(values)) = (v.is_finite(), q.discrete_values()) {
                let list: Vec<String> = values.iter().map(|&x| fmt_number(x)).collect();
                format!(
                    "`{}` = {} must be one of {}",
                    self.name,
                    fmt_number(v),
                    list.join(", ")
                )
            } else if v.is_finite() {
                format!(
                    "`{}` = {} is outside [{}, {}]{}",
                    self.name,
                    fmt_number(v),
                    fmt_number(lo),
                    fmt_number(hi),
                    unit_suffix(q.unit())
                )
            } else {
                format!("`{}` = {v} is not a finite number", self.name)
            },
        )
    }
}

/// ` UNIT` after a range, or nothing for a dimensionless one (FMI's unit "1": a law code read
/// "outside [0, 4] 1").
fn unit_suffix(unit: &str) -> String {
    match unit {
        "" | "1" => String::new(),
        u => format!(" {u}"),
    }
}

impl Variable {
    /// [`Variable::check`] of a variable without a quantity: in its [`Variable::range`] (a
    /// whole number if it is an Integer); nothing if it has none (it is computed).
    fn check_in_range(&self, v: f64) -> Result<(), String> {
        let Some((lo, hi)) = self.range.filter(|_| !self.causality.is_computed()) else {
            return Err(format!(
                "`{}` is computed (an output or a local)",
                self.name
            ));
        };
        if !v.is_finite() {
            return Err(format!("`{}` = {v} is not a finite number", self.name));
        }
        if self.integer && v.fract() != 0.0 {
            return Err(format!(
                "`{}` = {} is not a whole number",
                self.name,
                fmt_number(v)
            ));
        }
        if v < lo || v > hi {
            return Err(format!(
                "`{}` = {} is outside [{}, {}]{}",
                self.name,
                fmt_number(v),
                fmt_number(lo),
                fmt_number(hi),
                unit_suffix(self.unit)
            ));
        }
        Ok(())
    }

    /// The `<Real …/>` or `<Integer …/>` element of the FMI 2.0 description.
    fn type_element(&self, derivative: &str) -> String {
        if self.integer {
            let (lo, hi) = self.range.expect("an Integer has a range");
            let start = self
                .start
                .map(|s| format!(" start=\"{}\"", s as i64))
                .unwrap_or_default();
            return format!(
                "      <Integer min=\"{}\" max=\"{}\"{start}/>\n",
                lo as i64, hi as i64
            );
        }
        let u = unit(self.unit).expect("every variable's unit is in UNITS");
        format!(
            "      <Real unit=\"{}\" displayUnit=\"{}\"{}{}{derivative}/>\n",
            u.name,
            u.display,
            self.range_attributes(),
            start_attribute(self.start.as_slice())
        )
    }
}

/// The DefaultExperiment's tolerance: what a Model-Exchange importer's integrator uses unless
/// told otherwise (fmpy's CVode: relative, and absolute too since the states' nominals are 1;
/// fmpy's own default, 1e-5, leaves errors of 2.0e-3 of the peak on a road step).
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// A model's static description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    /// `modelName` and `modelIdentifier` (the shared library's file name).
    pub identifier: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// The variables; value reference = index.
    pub variables: &'static [Variable],
    /// DefaultExperiment (start, stop, step) \[s\].
    pub default_experiment: (f64, f64, f64),
    /// Model Exchange's continuous states, by name, in state-vector order (each has a
    /// `der(…)` variable).
    pub states: &'static [&'static str],
    /// A sampled model for FMI 2.0 Co-Simulation only (the controller): no Model Exchange, no
    /// input interpolation, no directional derivatives, not in the FMI 3.0 archives.
    pub co_simulation_only: bool,
    /// The value reference of the local whose value is the model's one event indicator
    /// (Model Exchange's state event: the slack tyre's contact switch), if it has one. FMI 2.0
    /// declares `numberOfEventIndicators` from it, FMI 3.0 an `EventIndicator` element.
    pub event_indicator: Option<u32>,
}

impl ModelInfo {
    /// The value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32)
    }

    /// How many event indicators the model has (0 or 1: [`ModelInfo::event_indicator`]).
    pub fn n_event_indicators(&self) -> usize {
        usize::from(self.event_indicator.is_some())
    }

    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&'static Variable> {
        self.variables.get(vr as usize)
    }

    /// Value references of the continuous states, in state-vector order.
    pub fn state_vrs(&self) -> Vec<u32> {
        self.states
            .iter()
            .map(|n| self.vr(n).expect("a state names a variable"))
            .collect()
    }

    /// Value references of the state derivatives, in state-vector order.
    pub fn derivative_vrs(&self) -> Vec<u32> {
        self.states
            .iter()
            .map(|n| {
                self.variables
                    .iter()
                    .position(|v| v.derivative_of == Some(*n))
                    .expect("every state has a derivative variable") as u32
            })
            .collect()
    }

    /// Value references of every variable of causality `c`, in table order.
    pub fn with_causality(&self, c: Causality) -> Vec<u32> {
        (0..self.variables.len() as u32)
            .filter(|&vr| self.variables[vr as usize].causality == c)
            .collect()
    }

    /// The opening `<fmiModelDescription …>` tag of FMI version `fmi_version`, with the
    /// model's identity in attribute `id_attr` (`guid`, `instantiationToken`) and `extra`
    /// attributes at its end.
    pub(crate) fn root_element(
        &self,
        fmi_version: &str,
        id_attr: &str,
        id: &str,
        extra: &str,
    ) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <fmiModelDescription fmiVersion=\"{fmi_version}\" modelName=\"{name}\" \
             {id_attr}=\"{id}\" description=\"{desc}\" author=\"suspension project\" \
             version=\"{ver}\" generationTool=\"suspension-fmu {ver}\" \
             variableNamingConvention=\"flat\"{extra}>\n",
            name = self.identifier,
            desc = escape(self.description),
            ver = env!("CARGO_PKG_VERSION"),
        )
    }

    /// `<UnitDefinitions>` of the units the variables use, and of `also`.
    pub(crate) fn unit_definitions(&self, also: &[&str]) -> String {
        let mut s = String::from("  <UnitDefinitions>\n");
        for u in UNITS
            .iter()
            .filter(|u| also.contains(&u.name) || self.variables.iter().any(|v| v.unit == u.name))
        {
            let mut base = String::new();
            for (n, e) in [("kg", u.base.0), ("m", u.base.1), ("s", u.base.2)] {
                if e != 0 {
                    base.push_str(&format!(" {n}=\"{e}\""));
                }
            }
            s.push_str(&format!(
                "    <Unit name=\"{}\">\n      <BaseUnit{}/>\n      \
                 <DisplayUnit name=\"{}\" factor=\"{:?}\"/>\n    </Unit>\n",
                u.name, base, u.display, u.display_factor
            ));
        }
        s.push_str("  </UnitDefinitions>\n");
        s
    }

    /// `<LogCategories>` and `<DefaultExperiment>`, with each category's description passed
    /// through `describe` (FMI 3.0 renames the functions and statuses it names).
    pub(crate) fn log_categories_and_experiment(
        &self,
        describe: impl Fn(&str) -> String,
    ) -> String {
        let mut s = String::from("  <LogCategories>\n");
        for (name, desc) in crate::instance::LOG_CATEGORIES {
            s.push_str(&format!(
                "    <Category name=\"{name}\" description=\"{}\"/>\n",
                escape(&describe(desc))
            ));
        }
        s.push_str("  </LogCategories>\n");
        let (t0, t1, dt) = self.default_experiment;
        s.push_str(&format!(
            "  <DefaultExperiment startTime=\"{t0:?}\" stopTime=\"{t1:?}\" \
             tolerance=\"{DEFAULT_TOLERANCE:?}\" stepSize=\"{dt:?}\"/>\n"
        ));
        s
    }

    /// The value references an output or derivative `vr` depends on (states and inputs),
    /// sorted.
    pub(crate) fn dependencies(&self, vr: u32) -> Vec<u32> {
        let v = &self.variables[vr as usize];
        let mut deps: Vec<u32> = v
            .depends_on_states
            .iter()
            .chain(v.depends_on)
            .map(|n| {
                self.vr(n)
                    .expect("dependency names a variable of the model")
            })
            .collect();
        deps.sort_unstable();
        deps
    }

    /// The initial unknowns, sorted: outputs, states and derivatives (all calculated at
    /// initialisation).
    pub(crate) fn initial_unknowns(&self) -> Vec<u32> {
        let mut initial: Vec<u32> = self
            .with_causality(Causality::Output)
            .into_iter()
            .chain(self.state_vrs())
            .chain(self.derivative_vrs())
            .collect();
        initial.sort_unstable();
        initial.dedup();
        initial
    }

    /// The model description with `guid` in it.
    fn xml_with_guid(&self, guid: &str) -> String {
        let mut s = self.root_element(
            "2.0",
            "guid",
            guid,
            &format!(" numberOfEventIndicators=\"{}\"", self.n_event_indicators()),
        );
        // A sampled (Co-Simulation only) model interpolates no input and has no derivatives.
        let capable = !self.co_simulation_only;
        // The schema's order: ModelExchange before CoSimulation (importers that validate, such
        // as libcosim's FMI Library, skip a ModelExchange element placed after it).
        if capable {
            // One binary, the same identifier: fmi2Instantiate's fmuType picks the interface.
            s.push_str(&format!(
                "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
                 completedIntegratorStepNotNeeded=\"true\" \
                 canBeInstantiatedOnlyOncePerProcess=\"false\" \
                 canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
                 canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"/>\n",
                self.identifier
            ));
        }
        s.push_str(&format!(
            "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
             canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"{capable}\" \
             maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
             canBeInstantiatedOnlyOncePerProcess=\"false\" \
             canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
             canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"{capable}\"/>\n",
            self.identifier
        ));
        s.push_str(&self.unit_definitions(&[]));
        s.push_str(&self.log_categories_and_experiment(str::to_string));
        s.push_str("  <ModelVariables>\n");
        for (vr, v) in self.variables.iter().enumerate() {
            s.push_str(&format!(
                "    <!-- index {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" \
                 description=\"{}\" causality=\"{}\" variability=\"{}\"{}>\n",
                vr + 1,
                v.name,
                escape(v.description),
                v.causality.as_str(),
                v.causality.variability(),
                v.initial_attribute()
            ));
            let derivative = v
                .derivative_of
                .map(|n| {
                    let i = self.vr(n).expect("a derivative names its state");
                    format!(" derivative=\"{}\"", i + 1)
                })
                .unwrap_or_default();
            s.push_str(&v.type_element(&derivative));
            s.push_str("    </ScalarVariable>\n");
        }
        s.push_str("  </ModelVariables>\n");
        s.push_str("  <ModelStructure>\n    <Outputs>\n");
        for vr in self.with_causality(Causality::Output) {
            s.push_str(&self.unknown(vr));
        }
        s.push_str("    </Outputs>\n");
        // The schema wants at least one Unknown in a Derivatives element: none without states.
        if !self.states.is_empty() {
            s.push_str("    <Derivatives>\n");
            for vr in self.derivative_vrs() {
                s.push_str(&self.unknown(vr));
            }
            s.push_str("    </Derivatives>\n");
        }
        s.push_str("    <InitialUnknowns>\n");
        // By index.
        for vr in self.initial_unknowns() {
            s.push_str(&format!("      <Unknown index=\"{}\"/>\n", vr + 1));
        }
        s.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
        s
    }

    /// `<Unknown index dependencies>` of output or derivative `vr`: the states and inputs it
    /// depends on, by index.
    fn unknown(&self, vr: u32) -> String {
        let deps: Vec<String> = self
            .dependencies(vr)
            .iter()
            .map(|d| (d + 1).to_string())
            .collect();
        format!(
            "      <Unknown index=\"{}\" dependencies=\"{}\"/>\n",
            vr + 1,
            deps.join(" ")
        )
    }

    /// The GUID: a 128-bit FNV-1a hash of the description without it, so any change in the
    /// description changes it.
    pub fn guid(&self) -> String {
        hash_id(&self.xml_with_guid(""))
    }

    /// The complete `modelDescription.xml`.
    pub fn model_description(&self) -> String {
        self.xml_with_guid(&self.guid())
    }
}

/// ` start="…"` of `values` (space-separated, as FMI 3.0 writes an array's start values;
/// empty for none).
pub(crate) fn start_attribute(values: &[f64]) -> String {
    if values.is_empty() {
        return String::new();
    }
    let list: Vec<String> = values.iter().map(|x| format!("{x:?}")).collect();
    format!(" start=\"{}\"", list.join(" "))
}

/// `s` with `&`, `<`, `>` and `"` escaped for an XML attribute (also used by the FMI 3.0 writer).
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The 128-bit FNV-1a hash of `text` as a GUID, `{8-4-4-4-12}` hex digits (the FMI 2.0 GUID
/// and the FMI 3.0 instantiation token of a description are this of its text without them).
pub fn hash_id(text: &str) -> String {
    let hex = format!("{:032x}", fnv1a_128(text.as_bytes()));
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// 128-bit FNV-1a.
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h = OFFSET;
    for &b in bytes {
        h ^= b as u128;
        h = h.wrapping_mul(PRIME);
    }
    h
}
