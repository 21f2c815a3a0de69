//! The boards: the ten-link model's segments, and which board is on each
//! (`--boards`).

use mimu_calib::skeleton::Skeleton;

use super::args::LiveArgs;
use crate::Failure;

/// The ten-link model's segments, in its order: every board is on one.
pub fn ten_link_names() -> Result<Vec<String>, Failure> {
    Ok(Skeleton::paper_ten_link_for_height(1.75)?
        .segments()
        .iter()
        .map(|g| g.name.clone())
        .collect())
}

/// The boards' ids in the order of `names`: from `--boards`, else 0 to 9.
pub fn board_ids(args: &LiveArgs, names: &[String]) -> Result<Vec<u16>, Failure> {
    let Some(path) = args.boards.as_deref().filter(|_| args.simulate.is_none()) else {
        return (0..names.len())
            .map(|i| u16::try_from(i).map_err(fail))
            .collect();
    };
    let text = std::fs::read_to_string(path).map_err(crate::io_at(path))?;
    let mut ids: Vec<Option<u16>> = vec![None; names.len()];
    let bad =
        |k: usize, why: String| Failure::Input(format!("{} line {}: {why}", path.display(), k + 1));
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty()
            || line.starts_with('#')
            || (k == 0 && line.eq_ignore_ascii_case("id,segment"))
        {
            continue;
        }
        let Some((id, segment)) = line.split_once(',') else {
            return Err(bad(k, "not `id,segment`".into()));
        };
        let id: u16 = id
            .trim()
            .parse()
            .map_err(|_| bad(k, format!("{:?} is not a board id (0 to 65535)", id.trim())))?;
        let Some(i) = names.iter().position(|n| n == segment.trim()) else {
            return Err(bad(
                k,
                format!(
                    "no segment {:?}; there are {}",
                    segment.trim(),
                    names.join(", ")
                ),
            ));
        };
        if ids.contains(&Some(id)) {
            return Err(bad(k, format!("board {id} is on two segments")));
        }
        if ids[i].replace(id).is_some() {
            return Err(bad(k, format!("{} has two boards", names[i])));
        }
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&ids)
        .filter(|(_, id)| id.is_none())
        .map(|(n, _)| n.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(Failure::Input(format!(
            "{}: no board on {}",
            path.display(),
            missing.join(", ")
        )));
    }
    Ok(ids.into_iter().flatten().collect())
}

pub fn fail(e: impl std::fmt::Display) -> Failure {
    Failure::Input(e.to_string())
}
