//! Time, owned by the application layer so tests can fix it.

/// A point in time as the API and the store show it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Timestamp {
    /// RFC 3339, UTC, millisecond precision, fixed width (sorts correctly as text).
    pub text: String,
    /// Milliseconds since the Unix epoch.
    pub ms: i64,
}

/// Where the session service reads the time from.
pub trait Clock: Send + Sync {
    fn now(&self) -> Timestamp;
}

/// The system clock.
#[derive(Clone, Copy, Debug, Default)]
pub struct SystemClock;

impl Clock for SystemClock {
    fn now(&self) -> Timestamp {
        now()
    }
}

/// The current time as a [`Timestamp`].
pub fn now() -> Timestamp {
    const FORMAT: &[time::format_description::BorrowedFormatItem<'_>] = time::macros::format_description!(
        "[year]-[month]-[day]T[hour]:[minute]:[second].[subsecond digits:3]Z"
    );
    let t = time::OffsetDateTime::now_utc();
    let ms = (t.unix_timestamp_nanos() / 1_000_000) as i64;
    Timestamp {
        text: t.format(FORMAT).unwrap_or_default(),
        ms,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn timestamps_have_fixed_width_milliseconds() {
        let t = super::now();
        assert_eq!(t.text.len(), "2026-12-13T06:24:57.300Z".len(), "{}", t.text);
        assert!(
            t.text.ends_with('Z') && t.text.as_bytes()[19] == b'.',
            "{}",
            t.text
        );
        let parsed =
            time::OffsetDateTime::parse(&t.text, &time::format_description::well_known::Rfc3339)
                .unwrap();
        assert_eq!((parsed.unix_timestamp_nanos() / 1_000_000) as i64, t.ms);
    }
}
