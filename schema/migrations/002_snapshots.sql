-- The final configuration of each computed job (disks, walls, contact forces: the engine's
-- dump_json), for the page's picture of the contact network. NULL for results stored before.
ALTER TABLE results ADD COLUMN snapshot TEXT;
