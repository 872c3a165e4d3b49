# dilatancy-worker: claims jobs from the server over HTTP and runs the engine (server/API.md).
