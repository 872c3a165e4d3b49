# dilatancy-server (see API.md)
