-- A sweep's description and tags (issue 16): what it was for, in the user's words, and labels
-- to find it by (GET /api/sweeps?tag=). Both editable later (PATCH /api/sweeps/{id}).
ALTER TABLE sweeps ADD COLUMN description TEXT NOT NULL DEFAULT '';
ALTER TABLE sweeps ADD COLUMN tags TEXT NOT NULL DEFAULT '[]';  -- a JSON array of strings
