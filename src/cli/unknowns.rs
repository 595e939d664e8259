//! `mupqbaf evaluate --unknown …`: the issue-25 fields of a `/v1/evaluate` body from the command
//! line. Each flag sets the body field of the same name (a flag given overrides the body's field).

use std::collections::BTreeMap;

use clap::Args;

use mupqbaf::api::evaluate::EvaluateRequest;
use mupqbaf::app::Rejection;

#[derive(Args, Debug, Default)]
pub struct UnknownArgs {
    /// Arguments whose activation is not known, comma-separated (`unknown`).
    #[arg(long, value_delimiter = ',', value_name = "IDS")]
    pub unknown: Option<Vec<String>>,
    /// Prior probability that each unknown is active, comma-separated in `--unknown` order
    /// (`p_active`).
    #[arg(long, value_delimiter = ',', value_name = "PROBABILITIES")]
    pub p_active: Option<Vec<f64>>,
    /// Rank what to check next (`next`).
    #[arg(long)]
    pub next: bool,
    /// Add the decision's margin (`robustness`).
    #[arg(long)]
    pub robustness: bool,
    /// A user's preference order, `USER=ORDER` (`orders`), e.g. `caregiver='CG4 > CG5'`;
    /// repeatable.
    #[arg(long = "order", value_name = "USER=ORDER")]
    pub orders: Vec<String>,
    /// The base score extraction function for the orders (`extraction`).
    #[arg(long)]
    pub extraction: Option<String>,
}

impl UnknownArgs {
    /// The request with the flags' fields set.
    pub fn apply(&self, mut req: EvaluateRequest) -> Result<EvaluateRequest, Rejection> {
        if let Some(u) = &self.unknown {
            req.unknown = Some(u.clone());
        }
        if let Some(p) = &self.p_active {
            req.p_active = Some(p.clone());
        }
        if self.next {
            req.next = Some(true);
        }
        if self.robustness {
            req.robustness = Some(true);
        }
        if !self.orders.is_empty() {
            let mut orders = BTreeMap::new();
            for o in &self.orders {
                let (user, order) = o.split_once('=').ok_or_else(|| {
                    Rejection::invalid("--order", format!("{o:?} is not USER=ORDER"))
                })?;
                orders.insert(user.trim().to_string(), order.to_string());
            }
            req.orders = Some(orders);
        }
        if let Some(e) = &self.extraction {
            req.extraction = Some(e.clone());
        }
        Ok(req)
    }
}
