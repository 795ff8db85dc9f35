//! `Error::name()` is the snake_case of each variant's name as `Debug` prints it: one stable name per variant,
//! derived here independently of the hand-written table.

use azbias_asterix::Error;

fn snake_case_of_variant(error: &Error) -> String {
    let debug = format!("{error:?}");
    let mut name = String::new();
    for character in debug.chars().take_while(|character| character.is_alphanumeric()) {
        if character.is_uppercase() && !name.is_empty() {
            name.push('_');
        }
        name.push(character.to_ascii_lowercase());
    }
    name
}

#[test]
fn every_variant_is_named_by_its_snake_case() {
    let every_variant = [
        Error::TruncatedBlock {
            declared: 9,
            available: 4,
        },
        Error::BlockLengthTooSmall { declared: 2 },
        Error::UnknownCategory { category: 205 },
        Error::FspecRunsPastEnd,
        Error::FspecTooLong,
        Error::EmptyRecord,
        Error::UndefinedItem { frn: 3 },
        Error::TruncatedItem { frn: 3 },
        Error::InvalidItem { frn: 3 },
        Error::MissingTargetDescriptor,
        Error::MissingItem { item: 40 },
        Error::BufferTooSmall {
            needed: 9,
            available: 4,
        },
        Error::ValueOutOfRange,
        Error::CategoryMismatch { block: 48, record: 34 },
    ];
    for error in every_variant {
        assert_eq!(error.name(), snake_case_of_variant(&error), "{error:?}");
    }
    let mut names: Vec<_> = every_variant.iter().map(Error::name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), every_variant.len(), "two variants share a name");
}
