-- Stored format 1: every JSON document is tagged with the format it is written in, so later
-- formats can be told apart and read (src/store/format.rs). 0.1.0 wrote the format-1 layouts
-- untagged; this tags them. The actor of a change already has its own column, so the copy 0.1.0
-- kept inside the change document is dropped. json_set keeps number literals as written.

UPDATE frameworks SET spec = json_set(spec, '$.format', 1);

UPDATE sessions
SET snapshot = json_set(snapshot, '$.format', 1),
    decision = json_set(decision, '$.format', 1);

UPDATE events
SET change = json_set(json_remove(change, '$.actor'), '$.format', 1),
    decision = json_set(decision, '$.format', 1);
