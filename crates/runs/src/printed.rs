//! JSON for people and tables: every float rounded to 10 significant digits before it is
//! printed, so that a rate reads `0.8325`, not the `0.8324999999999999` that summing 0.0025s
//! leaves. Ten digits keep every digit a table or a comparison reads (they show three), and
//! the rounding is the same on every machine, so the reproducibility promise holds for the
//! printed text too. Checkpoints and league states keep their values whole: they are read back
//! as numbers, not read by people.

use serde::Serialize;
use serde_json::Value;

/// Significant digits a printed float keeps.
pub const SIGNIFICANT_DIGITS: usize = 10;

/// `value` as one line of JSON, floats rounded to [`SIGNIFICANT_DIGITS`].
pub fn json_line<T: Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(&rounded(value)).expect("a printed value serialises")
}

/// `value` as indented JSON, floats rounded to [`SIGNIFICANT_DIGITS`].
pub fn json_pretty<T: Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string_pretty(&rounded(value)).expect("a printed value serialises")
}

fn rounded<T: Serialize + ?Sized>(value: &T) -> Value {
    let mut value = serde_json::to_value(value).expect("a printed value serialises");
    round_floats(&mut value);
    value
}

fn round_floats(value: &mut Value) {
    match value {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().expect("an f64 number");
            // `{:e}` with a precision rounds to that many digits after the first, the shortest
            // round trip of the result then prints only the digits kept.
            let kept: f64 = format!("{x:.*e}", SIGNIFICANT_DIGITS - 1)
                .parse()
                .expect("a formatted float parses");
            if let Some(number) = serde_json::Number::from_f64(kept) {
                *n = number;
            }
        }
        Value::Array(items) => items.iter_mut().for_each(round_floats),
        Value::Object(map) => map.values_mut().for_each(round_floats),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sum_of_small_steps_prints_as_its_decimal() {
        let sum: f64 = (0..333).map(|_| 0.0025).sum();
        assert_ne!(
            sum.to_string(),
            "0.8325",
            "the case must be one that needs rounding"
        );
        assert_eq!(json_line(&serde_json::json!({"rate": sum})), r#"{"rate":0.8325}"#);
    }

    #[test]
    fn integers_and_nested_values_keep_their_form() {
        let v = serde_json::json!({"n": 12345678901234u64, "xs": [1.0 / 3.0, -2.5e-12], "s": "a"});
        assert_eq!(
            json_line(&v),
            r#"{"n":12345678901234,"s":"a","xs":[0.3333333333,-2.5e-12]}"#
        );
        assert!(json_pretty(&v).contains("0.3333333333"));
    }

    #[test]
    fn large_and_exact_values_are_unchanged() {
        for x in [0.0, 1.0, 0.5, 250.0, 1e300, 123456.789] {
            assert_eq!(json_line(&x).parse::<f64>().unwrap(), x);
        }
    }
}
