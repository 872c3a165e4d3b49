openapi: 3.0.3
info:
  title: dilatancy sweep service
  version: 0.1.0
  description: |
    The HTTP API of `dilatancy-server`: sweeps of the granular-physics engine's protocol over
    pressure x gamma x mu x seeds, queued as jobs, claimed and run by `dilatancy-worker`
    processes, with results stored once per job identity (canonical parameters plus the engine
    version). Prose contract: `docs/api.md`; where it and the implementation
    (`server/routes.cpp`, `server/service.cpp`, `server/store.cpp`, `server/sweep_spec.cpp`)
    disagree, this document follows the implementation.

    Conventions:

    - Request and response bodies are JSON (`application/json`) unless stated otherwise
      (`/api/results.csv` is `text/csv`, `/api/events` is `text/event-stream`). Request bodies
      are read as JSON whatever their Content-Type; duplicate keys, nesting deeper than 64
      levels and numbers out of the range of a double are 400.
    - Body size: the routes people use (`POST /api/sweeps`, `PATCH /api/sweeps/{id}`) and the
      worker routes claim, heartbeat, failure and release take bodies up to 1 MiB
      (`kMaxBodyBytes`); the worker result route (`/api/worker/jobs/{id}/result`), whose body
      carries the engine's series and the final configuration, takes up to 64 MiB
      (`kMaxResultBytes`). Over its route's limit a body is 413 with `field: "body"`
      (`request body over 1 MiB`, or `... 64 MiB`). A body over 64 MiB is refused by the HTTP
      layer on any route, before the route (and its token check) runs, with the 64 MiB message;
      routes that read no body (`cancel`, `retry`, the GETs) ignore smaller bodies. Errors the
      HTTP layer answers itself (e.g. a malformed request: 400 `HTTP error 400`) have the same
      `Error` shape, with `field: null` (`"body"` for 413).
    - Every time (`created_at`, `started_at`, `finished_at`, ...) is Unix seconds as a
      floating-point number.
    - Every error has one shape, `Error`: `{"error": message, "field": path or null}`, where
      `field` is the dotted/indexed path of the offending value in the request (JSON key,
      query parameter or path segment) or null when no single field is at fault.
    - Status codes: 400 bad input, 401 missing/wrong token, 404 unknown route or id, 405 a
      known route with the wrong method (with an `Allow` header listing the methods the path
      answers; `HEAD` is listed wherever `GET` is; see `components/responses/MethodNotAllowed`
      and each path's description), 409 a state conflict (retrying a sweep without failed
      jobs; a worker claiming with, or delivering a result from, an engine version other than
      the server's), 408 a request not received within `--request-timeout-s`, 413 a request
      body over its route's limit (1 MiB; 64 MiB for the worker result route), 503 a passing
      condition with `Retry-After` (the connection or stream cap, the worker reserve, a full
      disk: `field: "storage"`), 500 a bug. A refused request writes nothing. The limits are
      in API.md, "Limits". With `--private`, every `/api/` route needs the bearer token.
    - Path ids are decimal digits (`[0-9]+`); a path whose id segment is not all digits matches
      no route (404, `field: null`); an id too large for a 64-bit integer is 404 with
      `field: "id"`.
    - With a token (`--token T` or `DILATANCY_TOKEN`), every POST and PATCH must carry
      `Authorization: Bearer T` (401 otherwise, with `WWW-Authenticate: Bearer` and
      `field: "Authorization"`); GETs are open. Without a token nothing is checked. The server
      refuses to start on a non-loopback address without a token.
    - Static files (not part of this API, so not listed under `paths`): `/` serves the
      `--web DIR` folder (default: the source tree's `web/`, the sweep page), and
      `/vendor/plotly/` serves `node_modules/plotly.js-dist-min` beside that folder
      (`DIR/../node_modules/plotly.js-dist-min`, installed by `npm ci`; plotly.js is never
      fetched from the internet), each only when the folder exists. GET and HEAD requests look
      for a file first; a path that names no file falls through to the routes below (a JSON
      404 where none matches).
servers:
  - url: http://127.0.0.1:8080
    description: the default `--host` and `--port`
tags:
  - name: service
    description: health and presets
  - name: sweeps
    description: submitting, inspecting and steering sweeps
  - name: campaigns
    description: '"reproduce the paper" as one request, and its report with the claims checked'
  - name: jobs
    description: individual jobs of a sweep, and a done job's final configuration
  - name: results
    description: stored results, as JSON pages, CSV, or aggregated over seeds
  - name: events
    description: the server-sent change feed
  - name: worker
    description: the routes `dilatancy-worker` uses (same token rule as every POST)
  - name: offline
    description: jobs leased to a file for nodes that cannot reach the server, results imported
  - name: slurm
    description: pilot workers submitted to Slurm as one job array

paths:
  /api/health:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    get:
      tags: [service]
      operationId: getHealth
      summary: Liveness, engine build and worker counts
      security: []
      responses:
        '200':
          description: The server is up.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/presets:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    get:
      tags: [service]
      operationId: listPresets
      summary: The engine's named parameter sets
      description: At least `draft`, `standard` and `paper`; each with every engine parameter's value.
      security: []
      responses:
        '200':
          description: The presets, in the engine's order.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PresetList'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/result-fields:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    get:
      tags: [results]
      operationId: listResultFields
      summary: The measured quantities of a result, as one table
      description: |
        Issue 31: the one list (engine/include/dilatancy/result_fields.hpp) that names every measured field of a
        result: the keys of a `GET /api/results` row and of the CSV after the point, the means
        of `GET /api/results/aggregate`, the columns the Python client reads and the quantities
        the page can plot. `required`: every result has it (a number or null); otherwise results
        of an older engine have it null.
      security: []
      responses:
        '200':
          description: The fields, in the table's order.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ResultFieldList'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps:
    description: 'Other methods answer 405 (`Allow: GET, HEAD, POST`).'
    get:
      tags: [sweeps]
      operationId: listSweeps
      summary: Every sweep's summary, newest first
      description: Only `tag` is read; any other query parameter is 400.
      security: []
      parameters:
        - name: tag
          in: query
          required: false
          description: Only the sweeps whose `tags` hold this one.
          schema:
            type: string
      responses:
        '200':
          description: The sweeps, newest (highest id) first.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SweepList'
        '400':
          $ref: '#/components/responses/BadRequest'
        '500':
          $ref: '#/components/responses/InternalError'
    post:
      tags: [sweeps]
      operationId: createSweep
      summary: Submit a sweep
      description: |
        Expands to the product pressure x gamma x mu x seeds (iterated pressure, mu, gamma,
        seed), duplicates (same identity) dropped. Each axis absent means the single value of
        the preset (after `params`). Each job's parameters are validated by the engine's
        `dilatancy::validate` (ranges and the constraints between fields: `dt` below the
        stability limit for the job's mu, at least 20 steps per cycle, `samples_per_cycle` not
        above the steps per cycle, at most 1e13 shear steps); an error names the axis element
        (`gamma[2]`, `gamma.log[0]`, `gamma.log`, `seeds[1]`), `params.KEY`, `preset`, `name`,
        `priority` or an unknown key. The sweep may expand to at most 100000 jobs (400 with
        `field: null` and the cap in the message).

        With a `goal` (`Goal`; API.md, "Adaptive sweeps") the grid is round 0 and the server
        refines the sweep itself, round by round (`GET /api/sweeps/{id}/refinement`). Besides
        the goal's own keys (`goal.KEY`, with its range; `goal` when it is not an object or
        names neither `delta_phi_error` nor `gamma_resolution`), a goal is refused with
        `field: "seeds"` (a `delta_phi_error` with fewer than 2 seeds), `"gamma"` (a
        `gamma_resolution` with fewer than 2 values of gamma above 0), `"goal"` (with a
        `study`: a study takes no goal) and `"goal.budget_cpu_s"` (a budget below the initial
        grid's estimated cost, `estimated_cpu_s` with the jobs that will reuse a stored result
        included, scaled by this server's recent CPU time against the estimates once it has 3
        results). Nothing is written then.

        A job whose identity already has a stored result is created `done`, linked to that
        result and counted in `reused`.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/SweepRequest'
            examples:
              demo:
                summary: The example of API.md
                value:
                  name: demo
                  pressure: [0.002]
                  gamma: {log: [0.0001, 0.1, 4]}
                  mu: {linear: [0.5, 1, 2]}
                  seeds: [1, 7, 9]
                  preset: draft
                  params: {n: 400}
                  priority: 0
              minimal:
                summary: One job of the standard preset
                value:
                  name: one job
              adaptive:
                summary: A grid the server refines until gamma_c is bracketed within a factor 3
                value:
                  name: adaptive
                  pressure: [0.002]
                  gamma: {log: [0.0001, 1, 5]}
                  mu: [0.1, 1]
                  seeds: 3
                  preset: draft
                  goal: {gamma_resolution: 3, max_rounds: 4}
      responses:
        '201':
          description: Created. Jobs are queued (or done, where reused).
          headers:
            Location:
              description: The new sweep's URL, `/api/sweeps/{id}`.
              schema:
                type: string
                example: /api/sweeps/3
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SweepCreated'
              example:
                id: 3
                jobs: 8
                reused: 2
                url: /api/sweeps/3
                estimated_cpu_s: 5.9
                estimate_measured: true
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps/{id}:
    description: 'Other methods answer 405 (`Allow: GET, HEAD, PATCH`).'
    parameters:
      - $ref: '#/components/parameters/SweepId'
    get:
      tags: [sweeps]
      operationId: getSweep
      summary: One sweep's summary
      security: []
      responses:
        '200':
          description: The sweep.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Sweep'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'
    patch:
      tags: [sweeps]
      operationId: updateSweep
      summary: Change a sweep's priority
      description: |
        Sets the priority of the sweep and of every one of its jobs (higher is claimed first).
        `priority` is read as POST `/api/sweeps` reads it: any JSON number with a whole value
        (`5` or `5.0`) in [-1000000, 1000000]; anything else, out-of-range values included
        (e.g. `1e6 + 1`, `2^64 - 1`), is 400 with `field: "priority"` (never wrapped around).
        `spec` keeps the priority the sweep was submitted with. The body is validated before
        the sweep is looked up (400 before 404).
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/SweepPatch'
            example:
              priority: 10
      responses:
        '200':
          description: The updated sweep summary.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Sweep'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps/{id}/cancel:
    description: 'Other methods answer 405 (`Allow: POST`).'
    parameters:
      - $ref: '#/components/parameters/SweepId'
    post:
      tags: [sweeps]
      operationId: cancelSweep
      summary: Cancel a sweep's queued and running jobs
      description: |
        Queued and running jobs become `cancelled`; running workers are told to stop at their
        next heartbeat (`{"continue": false, "reason": "cancelled"}`). Takes no body, or `{}`;
        any other body is refused with 400 and nothing is cancelled. Cancelling a sweep with nothing left to cancel answers 200 with
        `cancelled: 0`.
      security:
        - bearerAuth: []
      responses:
        '200':
          description: How many jobs were cancelled.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CancelResult'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps/{id}/retry:
    description: 'Other methods answer 405 (`Allow: POST`).'
    parameters:
      - $ref: '#/components/parameters/SweepId'
    post:
      tags: [sweeps]
      operationId: retrySweep
      summary: Requeue a sweep's failed jobs
      description: |
        Failed jobs only go back to `queued` with attempts reset (worker, progress and times
        cleared; the last error is kept until the job succeeds). Takes no body, or `{}`; any
        other body is refused with 400 and nothing is requeued.
      security:
        - bearerAuth: []
      responses:
        '200':
          description: How many jobs were requeued (at least one).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RetryResult'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          description: 'The sweep has no failed jobs to retry (`field: null`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              example:
                error: sweep 3 has no failed jobs to retry
                field: null
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps/{id}/study:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    parameters:
      - $ref: '#/components/parameters/SweepId'
    get:
      tags: [sweeps]
      operationId: getStudy
      summary: A study sweep's accuracy and cost, measured
      description: |
        For each reference point and knob, each setting's δφ against the knob's accurate end;
        each preset against the reference preset; the CPU and wall seconds of each; the cost
        model's fit. Partial while the sweep runs. `/api/sweeps/{id}/study.csv`: the points as
        CSV (`reference,pressure,gamma,mu,knob,value,preset,jobs,done,delta_phi,delta_phi_se,cpu_s,wall_s,is_reference,error,combined_se,z,significant`).
        No query parameters.
      security: []
      responses:
        '200':
          description: The analysis.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StudyAnalysis'
        '400':
          $ref: '#/components/responses/BadRequest'
        '404':
          description: 'No such sweep, or the sweep is no study (`field: "id"`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps/{id}/study.csv:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    parameters:
      - $ref: '#/components/parameters/SweepId'
    get:
      tags: [sweeps]
      operationId: getStudyCsv
      summary: A study sweep's points as CSV
      description: |
        The points of `GET /api/sweeps/{id}/study` as CSV, one row per point, header
        `reference,pressure,gamma,mu,knob,value,preset,jobs,done,delta_phi,delta_phi_se,cpu_s,wall_s,is_reference,error,combined_se,z,significant`.
        No query parameters.
      security: []
      responses:
        '200':
          description: The points.
          content:
            text/csv:
              schema: {type: string}
        '404':
          description: 'No such sweep, or the sweep is no study (`field: "id"`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps/{id}/refinement:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    parameters:
      - $ref: '#/components/parameters/SweepId'
    get:
      tags: [sweeps]
      operationId: getRefinement
      summary: An adaptive sweep's refinement, round by round, and where its curves' features stand
      description: |
        For a sweep or campaign with a `goal` (API.md, "Adaptive sweeps"): the goal (every key,
        the defaults filled in, null where unset), the latest round's state, outcome and
        reason, the CPU seconds spent against the budget, every round with its decisions and
        their reasons (round 0 is the grid; the last round of a stopped refinement adds no
        jobs and carries the stop), and for each curve (P̂, μ) the bracket of γ_c and the
        neighbourhood of δφ_max as they stand (partial while it runs). Query parameters are
        not read.
      security: []
      responses:
        '200':
          description: The refinement.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Refinement'
        '404':
          description: 'No such sweep, or the sweep has no goal (`field: "id"`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              example:
                error: 'sweep 3 has no goal: it is not refined'
                field: id
        '500':
          $ref: '#/components/responses/InternalError'

  /api/sweeps/{id}/jobs:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    parameters:
      - $ref: '#/components/parameters/SweepId'
    get:
      tags: [jobs]
      operationId: listSweepJobs
      summary: A page of a sweep's jobs, by id
      description: |
        Jobs in id order, without `result` and `provenance`. Unknown or repeated query
        parameters are 400; the query is validated before the sweep is looked up.
      security: []
      parameters:
        - name: state
          in: query
          required: false
          description: Only jobs in this state.
          schema:
            $ref: '#/components/schemas/JobState'
        - $ref: '#/components/parameters/Limit'
        - $ref: '#/components/parameters/Offset'
      responses:
        '200':
          description: A page of jobs.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobsPage'
        '400':
          $ref: '#/components/responses/BadRequest'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/campaigns:
    description: 'Other methods answer 405 (`Allow: GET, HEAD, POST`). API.md, "Campaigns".'
    get:
      tags: [campaigns]
      operationId: listCampaigns
      summary: Every campaign's sweep summary, newest first
      security: []
      responses:
        '200':
          description: '`{"campaigns": [sweep summary]}`; a campaign''s spec is `{"name", "campaign": definition}`.'
          content:
            application/json:
              schema:
                type: object
                required: [campaigns]
                properties:
                  campaigns:
                    type: array
                    items:
                      type: object
        '400':
          $ref: '#/components/responses/BadRequest'
    post:
      tags: [campaigns]
      operationId: createCampaign
      summary: Reproduce the paper as one request (or, with dry_run, count and estimate it)
      description: |
        The union of the parts' products (default: the paper's grid behind Figs. 2-4) on one
        preset (default paper) and params, seeds 1 … k (default 3), as one sweep. Stored
        results are reused by identity. With `dry_run: true` nothing is written (200).

        With a `goal` (`Goal`; API.md, "Adaptive sweeps") the campaign's grid is round 0 and
        the server refines it as it refines a sweep (`GET /api/sweeps/{id}/refinement`; the
        report runs the claims on the refined points too). Besides the goal's own keys
        (`goal.KEY`, with its range; `goal` when it is not an object or names neither
        `delta_phi_error` nor `gamma_resolution`), a goal is refused with `field: "seeds"` (a
        `delta_phi_error` with `seeds` below 2) and `"goal.budget_cpu_s"` (a budget below the
        estimated cost of all of the grid's jobs, those with a stored result included, scaled
        as `estimate_scale`), also with `dry_run`. Unlike a
        sweep, a campaign is not refused for a `gamma_resolution` with fewer than 2 values of
        gamma above 0 on a curve (such a curve gets no gamma inserted).
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [kind]
              additionalProperties: false
              properties:
                kind: {type: string, enum: [paper]}
                name: {type: string, minLength: 1, maxLength: 200}
                preset: {type: string}
                params: {type: object}
                seeds: {type: integer, minimum: 1, maximum: 1000}
                parts:
                  type: array
                  minItems: 1
                  maxItems: 100
                  items:
                    type: object
                    required: [pressure, mu]
                    additionalProperties: false
                    properties:
                      figure: {type: string}
                      pressure: {}
                      mu: {}
                      gamma: {}
                gamma: {description: an axis replacing every part's gamma}
                priority: {type: integer}
                dry_run: {type: boolean}
                goal:
                  $ref: '#/components/schemas/Goal'
            examples:
              paper:
                summary: The paper's grid at N = 1000, counted and estimated
                value: {kind: paper, preset: paper, params: {n: 1000}, seeds: 3, dry_run: true}
              adaptive:
                summary: The paper's grid, refined until gamma_c and delta_phi_max are located within a factor 1.26, within a budget
                value: {kind: paper, preset: paper, seeds: 3, goal: {gamma_resolution: 1.26, delta_phi_error: 0.0002, budget_cpu_s: 1000000}, dry_run: true}
      responses:
        '200':
          description: 'Dry run: `{"jobs", "reused", "to_run", "estimated_cpu_s", "estimated_wall_s", "workers", "estimate_measured", "dry_run": true}`.'
          content:
            application/json:
              schema: {type: object}
        '201':
          description: 'Created: the same numbers and `"id", "url", "report_url"`.'
          headers:
            Location:
              description: The campaign's URL, `/api/campaigns/{id}`.
              schema: {type: string}
          content:
            application/json:
              schema: {type: object}
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
  /api/campaigns/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: integer}}
    get:
      tags: [campaigns]
      operationId: getCampaign
      summary: A campaign's sweep summary (404 for a sweep that is no campaign)
      security: []
      responses:
        '200':
          description: The sweep summary.
          content:
            application/json:
              schema: {type: object}
        '404':
          $ref: '#/components/responses/NotFound'
  /api/campaigns/{id}/report:
    parameters:
      - {name: id, in: path, required: true, schema: {type: integer}}
    get:
      tags: [campaigns]
      operationId: getCampaignReport
      summary: The paper's claims checked on the campaign's stored results, with the figures' data
      description: 'API.md, "Campaigns": campaign, fidelity, cost, snapshot_job_id, engine, z, min_seeds, points, delta_phi_max, critical_strains, claims, phi_ini_dependence (the stored campaigns alike but for phi_ini: delta_phi_max and phi0 per (P, mu) against phi_ini).'
      security: []
      responses:
        '200':
          description: The report.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CampaignReport'
        '404':
          $ref: '#/components/responses/NotFound'

  /api/jobs/{id}:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJob
      summary: One job, with its result and provenance when done
      security: []
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/jobs/{id}/snapshot:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJobSnapshot
      summary: A done job's final configuration, as JSON, a LAMMPS dump or VTU
      description: |
        The final configuration of the job's stored result, as `dilatancy-run --dump` writes it
        (`dump_json` in `engine/json/engine_json.hpp`; `engine/include/dilatancy/dump.hpp`).
        `format=json` (the default) sends back the JSON text the worker delivered with the
        result (the shape of `Snapshot`; the server checked only that it is an object).
        `format=lammps` and `format=vtu` send it through the engine's writers, as
        `dilatancy-run --dump-format` writes them: a LAMMPS text dump (`dump custom`: `ITEM:
        UNITS`, `TIME`, `TIMESTEP`, `NUMBER OF ATOMS`, `BOX BOUNDS pp ff pp`, `ATOMS id type x y
        vx vy radius omegaz fx fy tqz`; type 1 bulk, 2 bottom wall, 3 top wall) or a VTK XML
        UnstructuredGrid (ASCII; a point and VTK_VERTEX per disk, point data id, kind,
        velocity, omega, diameter, force, torque); `part=contacts` the contacts instead (a
        LAMMPS `dump local`: `ENTRIES index id1 id2 fn ft sliding`; a VTU of VTK_LINE cells with
        cell data id1, id2, normal, tangential, sliding). Those answers carry
        `Content-Disposition: attachment; filename="snapshot-ID.lammps"` (`.lammps.local`,
        `.vtu`, `.contacts.vtu`). A reused job shows the snapshot of the result it is linked
        to. Every number is the engine's, exactly (the shortest text that reads back as the
        same double). Units: d0 = m0 = kn = 1.
      security: []
      parameters:
        - name: format
          in: query
          required: false
          description: json (default), lammps or vtu.
          schema:
            type: string
            enum: [json, lammps, vtu]
            default: json
        - name: part
          in: query
          required: false
          description: 'With format=lammps or vtu only: disks (default) or contacts.'
          schema:
            type: string
            enum: [disks, contacts]
            default: disks
      responses:
        '200':
          description: The snapshot.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Snapshot'
            text/plain:
              schema:
                type: string
                description: 'format=lammps: a LAMMPS dump custom, or with part=contacts a dump local.'
            application/xml:
              schema:
                type: string
                description: 'format=vtu: a VTK XML UnstructuredGrid (.vtu) of the disks, or with part=contacts of the contacts.'
        '400':
          description: 'An unknown format or part, part with format=json, or another query parameter (`field` names it).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              example:
                error: 'format: must be json, lammps or vtu, got "xyz"'
                field: format
        '404':
          description: >-
            No such job, or the job has no snapshot (`field: "id"`); or, for lammps and vtu,
            the stored snapshot lacks what the writers need, one stored before dumps carried
            ids, velocities and forces (`field: "format"`; format=json still serves it).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              examples:
                no_job:
                  value:
                    error: no job 42
                    field: id
                no_snapshot:
                  value:
                    error: job 42 has no snapshot (not done, or computed before snapshots were kept)
                    field: id
                old_snapshot:
                  value:
                    error: "job 42's snapshot cannot be written as vtu (particles.id: missing (a dump written before it was kept?)); format=json serves it as stored"
                    field: format
        '500':
          $ref: '#/components/responses/InternalError'

  /api/results:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    get:
      tags: [results]
      operationId: listResults
      summary: A page of stored results
      description: |
        Without `sweep`, one row per stored result (`job_id` = the job that computed it); with
        `sweep`, one row per done job of that sweep (`job_id` = that job, which may have reused
        another's result). Order: pressure, mu, gamma, seed, job_id. `pressure`, `mu` and
        `gamma` match within a relative 1e-9; `gamma_min` and `gamma_max` are inclusive bounds
        with the same tolerance. Unknown or repeated query parameters are 400.
      security: []
      parameters:
        - $ref: '#/components/parameters/FilterPressure'
        - $ref: '#/components/parameters/FilterMu'
        - $ref: '#/components/parameters/FilterGamma'
        - $ref: '#/components/parameters/FilterGammaMin'
        - $ref: '#/components/parameters/FilterGammaMax'
        - $ref: '#/components/parameters/FilterSweep'
        - $ref: '#/components/parameters/Limit'
        - $ref: '#/components/parameters/Offset'
      responses:
        '200':
          description: A page of result rows.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ResultsPage'
        '400':
          $ref: '#/components/responses/BadRequest'
        '404':
          description: 'The `sweep` filter names no sweep (`field: "sweep"`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              example:
                error: no sweep 42
                field: sweep
        '500':
          $ref: '#/components/responses/InternalError'

  /api/results.csv:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    get:
      tags: [results]
      operationId: exportResultsCsv
      summary: Every matching result row as CSV
      description: |
        The same filters and order as `/api/results`, every matching row (no pagination, so
        `limit` and `offset` are 400 here). A header line, then one line per row; floating-point
        numbers with 17 significant digits (`%.17g`), integers as integers, null values
        (non-finite engine outputs) as empty cells. Errors are JSON.
      security: []
      parameters:
        - $ref: '#/components/parameters/FilterPressure'
        - $ref: '#/components/parameters/FilterMu'
        - $ref: '#/components/parameters/FilterGamma'
        - $ref: '#/components/parameters/FilterGammaMin'
        - $ref: '#/components/parameters/FilterGammaMax'
        - $ref: '#/components/parameters/FilterSweep'
      responses:
        '200':
          description: The rows as CSV.
          headers:
            Content-Disposition:
              description: Always `attachment; filename="dilatancy-results.csv"`.
              schema:
                type: string
          content:
            text/csv:
              schema:
                type: string
              example: |
                job_id,sweep_id,pressure,gamma,mu,seed,delta_phi,delta_phi_err,phi0,storage_modulus,loss_modulus,stroboscopic_msd,irreversible_fraction,engine_version,finished_at
                1,1,0.002,0.01,1,1,-0.0012345678901234567,0.00012345678901234567,0.83412345678901234,0.012345678901234567,0.0012345678901234567,1.3450666666666667e-06,0.0058333333333333336,0.1.0,1717171717.1234567
        '400':
          $ref: '#/components/responses/BadRequest'
        '404':
          description: 'The `sweep` filter names no sweep (`field: "sweep"`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/results/aggregate:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    get:
      tags: [results]
      operationId: aggregateResults
      summary: Matching results grouped over seeds
      description: |
        The rows `/api/results` would give for the same filters (without `sweep`, one per
        stored result; with `sweep`, one per done job of that sweep, reused results included),
        grouped over seeds: the results of a group share every engine parameter but the seed
        (their job's canonical `params`) and the engine version, so results of different
        presets, N or frequencies at one (pressure, mu, gamma) are separate groups, never
        averaged as if they were seeds. `grouped_by` lists those keys. Real values equal to 9
        significant digits are one value (a log range computed by two sweeps may differ in the
        last bits); integers compare exactly. Groups come in the order of the `grouped_by`
        keys (pressure, then mu, then gamma, then the other parameters), all of them (no
        pagination, so `limit` and `offset` are 400 here, as is any other unknown or repeated
        query parameter). `total` is the number of groups. API.md speaks of at most 100000
        groups; the implementation sets no cap of its own.

        Per group: `n` counts the rows with a non-null `delta_phi`; `delta_phi` is their mean;
        `delta_phi_sem` the standard error of that mean between seeds
        (`sqrt(sum (x - mean)^2 / (n - 1) / n)`) when n > 1, else null; `delta_phi_err` equals
        `delta_phi_sem` when n > 1, else the mean of the group's non-null `delta_phi_err` (for
        one run, the run's own error). `phi0`, `storage_modulus` and `loss_modulus` are the
        means of their non-null values. A mean over no values is null.

        Made for the paper's figures: delta_phi(gamma) per mu at one pressure (Fig. 2),
        delta_phi_max(mu) per pressure (Fig. 3), delta_phi(gamma) per pressure at one mu
        (Fig. 4), and the (gamma, mu) phase diagram.
      security: []
      parameters:
        - $ref: '#/components/parameters/FilterPressure'
        - $ref: '#/components/parameters/FilterMu'
        - $ref: '#/components/parameters/FilterGamma'
        - $ref: '#/components/parameters/FilterGammaMin'
        - $ref: '#/components/parameters/FilterGammaMax'
        - $ref: '#/components/parameters/FilterSweep'
      responses:
        '200':
          description: Every group.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/AggregatePage'
        '400':
          $ref: '#/components/responses/BadRequest'
        '404':
          description: 'The `sweep` filter names no sweep (`field: "sweep"`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              example:
                error: no sweep 42
                field: sweep
        '500':
          $ref: '#/components/responses/InternalError'

  /api/events:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    get:
      tags: [events]
      operationId: streamEvents
      summary: Server-sent change events
      description: |
        A `text/event-stream` that stays open (`Cache-Control: no-cache`). It starts with
        `retry: 2000` and the comment `: dilatancy events`, then carries, for every change
        after the connection opened, frames of the form

            id: <RUN>-<SEQ>
            event: job | sweep
            data: <one line of JSON>

        RUN names the server process, SEQ counts its events. A reader that names the last id it
        saw (`Last-Event-ID` header, or `last_event_id` query) first gets every later event
        still in the ring (`--event-ring`, default 2000), in order; when they are gone (too
        old, or an id of another server run) it gets `event: resync` (data `{"reason"}`) and
        must reload what it shows. Each stream writes at most every 250 ms (events in between
        go out together). Past `--max-streams` open streams: 503 with `Retry-After`.

        - `job` (data: `JobEvent`, `{"id", "sweep_id", "state", "progress"}`): after a claim,
          a heartbeat that extended its lease, a result (for every job it made done, in any
          sweep), a failure report that was applied, a release, or a lease expiry.
        - `sweep` (data: `SweepEvent`, `{"id", "state", "counts", "progress", "eta_s"}`, and
          `"refinement": {"round", "state", "outcome"}` for a sweep with a goal): after each of
          those job changes (for the job's sweep), after a sweep is created, cancelled, retried
          or its priority changed, and after a refinement round is written. Creating,
          cancelling, retrying and refining publish no `job` events for the jobs they change.

        A comment line `: keep-alive` is sent after 15 s without events. A reader that falls
        more than the ring behind gets `event: resync`. The stream ends when the server stops.
      security: []
      parameters:
        - name: last_event_id
          in: query
          required: false
          description: The last event id seen, for clients that cannot set `Last-Event-ID`.
          schema:
            type: string
        - name: Last-Event-ID
          in: header
          required: false
          description: The last event id seen (EventSource sends it when it reconnects).
          schema:
            type: string
      x-sse-events:
        job:
          $ref: '#/components/schemas/JobEvent'
        sweep:
          $ref: '#/components/schemas/SweepEvent'
      responses:
        '200':
          description: The event stream.
          headers:
            Cache-Control:
              description: Always `no-cache`.
              schema:
                type: string
          content:
            text/event-stream:
              schema:
                type: string
              example: |
                retry: 2000
                : dilatancy events

                id: 1a2857a72993129-17
                event: job
                data: {"id":5,"progress":{"cycle":1.5,"cycles_total":5,"fraction":0.4,"phase":"shear","phi":0.8301},"state":"running","sweep_id":2}

                id: 1a2857a72993129-18
                event: sweep
                data: {"counts":{"cancelled":0,"done":3,"failed":0,"queued":4,"running":1},"eta_s":120.5,"id":2,"progress":0.425,"state":"running"}

                : keep-alive

  /api/worker/claim:
    description: 'Other methods answer 405 (`Allow: POST`).'
    post:
      tags: [worker]
      operationId: claimJob
      summary: Claim the next queued job
      description: |
        Takes the queued job of highest priority (then lowest id), atomically: it becomes
        `running` under this worker with a lease of `lease_s` seconds and its attempt count
        goes up by one. Records the worker as seen (for `workers.active` and the ETA), and the
        claim's `host` and `slurm_job` on the job. With `remaining_s` (a pilot with a time
        limit) only a job with `estimated_s × 1.5 + 10 ≤ remaining_s` is taken: 204 when none
        fits.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ClaimRequest'
            example:
              worker_id: host-123
              host: host
              engine_version: 0.1.0
      responses:
        '200':
          description: A job to run.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Claim'
        '204':
          description: No job is queued.
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '409':
          description: |
            The worker's `engine_version` differs from the server's (job identities carry the
            version); `field: "engine_version"`.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              example:
                error: worker engine version 0.0.9 differs from the server's 0.1.0; job identities carry the version
                field: engine_version
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/worker/jobs/{id}/heartbeat:
    description: 'Other methods answer 405 (`Allow: POST`).'
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      tags: [worker]
      operationId: heartbeatJob
      summary: Report progress and extend the lease
      description: |
        When the job is running under this worker and attempt, extends the lease by `lease_s`
        and stores the progress: `{"continue": true}`. Otherwise `{"continue": false}` with the
        reason: `cancelled` when the job (still this worker's attempt) was cancelled, else
        `lease lost` (another attempt holds it, it went back to the queue, failed, or was
        completed by a result of the same identity). 404 only when the job does not exist.

        The stored progress (what `Job.progress`, the job listing and `job` events show) is
        rebuilt from the request's: `phase`, `cycle`, `cycles_total`, `fraction`, `phi` and
        `phi_cycles`, each only when present and not null; other keys are dropped; no
        `progress` at all stores `{}`.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/HeartbeatRequest'
            examples:
              shear:
                summary: Mid-shear, as dilatancy-worker sends it
                value:
                  worker_id: host-123
                  attempt: 1
                  progress: {phase: shear, cycle: 1.5, cycles_total: 5, fraction: 0.4, phi: 0.8301,
                             phi_cycles: [0.83412, 0.83398]}
              growth:
                summary: Before the first shear cycle (null numbers are treated as absent)
                value:
                  worker_id: host-123
                  attempt: 1
                  progress: {phase: growth, cycle: 0, cycles_total: 5, fraction: 0, phi: null,
                             phi_cycles: []}
      responses:
        '200':
          description: Whether the worker should go on.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/HeartbeatResponse'
              examples:
                go_on:
                  value: {continue: true}
                stop:
                  value: {continue: false, reason: cancelled}
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/worker/jobs/{id}/result:
    description: 'Other methods answer 405 (`Allow: POST`).'
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      tags: [worker]
      operationId: reportResult
      summary: Deliver a job's result
      description: |
        Accepted whatever the hold (`worker_id` and `attempt` are validated but not compared
        with the job's): the result is deterministic, so one delivered after the lease was
        lost still counts. Stored once per identity (`duplicate: true` when the identity
        already had a result, which is kept). The job, and every other queued or running job
        with the same identity in any sweep, becomes `done`; this job also when it had failed
        meanwhile. Cancelled jobs stay cancelled.

        The body may be up to 64 MiB (`kMaxResultBytes`; the other routes that read a body
        take 1 MiB): the engine's series grows with `samples_per_cycle` x cycles. An optional
        `snapshot` (the final configuration, `Snapshot`) is stored with the result, and served
        by `GET /api/jobs/{id}/snapshot` for every job linked to that result; null or absent
        stores none. A duplicate keeps the first result, and its snapshot.

        `provenance.engine.version` must equal the server's engine version, which every job's
        identity names (409 otherwise; nothing is stored). The job is looked up (404) once
        `worker_id`, `attempt`, `result` and `provenance` passed their first checks and before
        the rest of the body is checked.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ResultRequest'
            example:
              worker_id: host-123
              attempt: 1
              result:
                kind: protocol
                delta_phi: -0.0012
                delta_phi_err: 0.0001
                phi0: 0.8341
                storage_modulus: 0.0123
                loss_modulus: 0.0012
                phi_cycles: [0.8341, 0.8336, 0.8330]
              provenance:
                host: host
                started_at: 1717171700.5
                finished_at: 1717171717.1
                wall_time_s: 16.6
                engine: {version: 0.1.0, git_commit: "3e75c6b", build_type: Release}
              snapshot:
                box: {lx: 40.5, ly: 38.2, periodic_y: false}
                particles: {x: [1.25], y: [2.75], diameter: [1]}
                contacts: []
      responses:
        '200':
          description: The result is stored.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ResultStored'
              example: {stored: true, duplicate: false}
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          description: |
            The result comes from another engine version than the server's
            (`field: "provenance.engine.version"`).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
              example:
                error: the result comes from engine 0.0.9, the job is for engine 0.1.0
                field: provenance.engine.version
        '413':
          $ref: '#/components/responses/ResultPayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/worker/jobs/{id}/failure:
    description: 'Other methods answer 405 (`Allow: POST`).'
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      tags: [worker]
      operationId: reportFailure
      summary: Report that an attempt failed
      description: |
        Applies only while the job is running under this worker and attempt. Not retryable
        (invalid parameters, unstable run), or out of attempts: the job becomes `failed` with
        the message kept (`error.error`, or the whole error object as JSON text when it has no
        string `error`; at most 2000 bytes). Retryable with attempts left: back to `queued`.
        `{"ignored": true}` when the attempt is no longer current; 404 only when the job does
        not exist.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/FailureRequest'
            example:
              worker_id: host-123
              attempt: 1
              error: {error: 'unstable: runaway overlap at step 1234', kind: unstable, step: 1234}
              retryable: false
      responses:
        '200':
          description: Whether the report was applied.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/FailureRecorded'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/worker/jobs/{id}/release:
    description: 'Other methods answer 405 (`Allow: POST`).'
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      tags: [worker]
      operationId: releaseJob
      summary: Give a running job back to the queue
      description: |
        A worker told to stop hands its job back: the job goes back to `queued` without
        counting the attempt. Applies only while the job is running under this worker and
        attempt (`released: false` otherwise); 404 only when the job does not exist.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ReleaseRequest'
            example:
              worker_id: host-123
              attempt: 1
      responses:
        '200':
          description: Whether the job was released.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Released'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/worker/jobs/{id}/checkpoint:
    description: 'Other methods answer 405 (`Allow: GET, POST`).'
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      tags: [worker]
      operationId: uploadCheckpoint
      summary: Keep the running job's latest checkpoint
      description: |
        Decoded and checked (format, checksum, engine version, the job's parameters) before it
        replaces the job's checkpoint; kept only while the job runs under this worker and
        attempt (`stored: false` otherwise). 400 (field `checkpoint`) names the reason.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/CheckpointUpload'
      responses:
        '200':
          description: '`{"stored": true, "bytes", "position"}` or `{"stored": false, "reason"}`.'
          content:
            application/json:
              schema:
                type: object
                required: [stored]
                properties:
                  stored:
                    type: boolean
                  bytes:
                    type: integer
                  position:
                    type: string
                  reason:
                    type: string
                    enum: [cancelled, lease lost]
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'
    get:
      tags: [worker]
      operationId: getCheckpoint
      summary: The job's latest checkpoint file
      responses:
        '200':
          description: The checkpoint file, as uploaded.
          content:
            application/octet-stream:
              schema:
                type: string
                format: binary
        '404':
          $ref: '#/components/responses/NotFound'

  /api/offline/export:
    description: 'Other methods answer 405 (`Allow: POST`).'
    post:
      tags: [offline]
      operationId: exportJobs
      summary: Lease queued jobs to a batch file
      description: |
        Up to `limit` queued jobs (of `sweep`, or of any sweep; highest priority first) become
        `running` under the worker id `export-N` with a lease of `lease_s`, in one
        transaction, and come back as a batch for `dilatancy-run --batch FILE --out RESULTS`.
        Results not imported before the lease ends are lost to the queue (the jobs go back,
        counting the attempt); imported later, they are still accepted.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ExportRequest'
            example:
              limit: 100
              lease_s: 86400
      responses:
        '200':
          description: The batch (its jobs may be empty).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Batch'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/offline/import:
    description: 'Other methods answer 405 (`Allow: POST`). Send `Content-Type: application/json` (httplib caps form-encoded bodies at 8 KiB).'
    post:
      tags: [offline]
      operationId: importResults
      summary: Import the results file of a batch
      description: |
        Every entry is checked before anything is stored; one bad entry refuses the whole
        file (400, its field) and stores nothing. A result must answer the job it names: its
        `result.params`, made canonical, with the engine version, must equal the job's
        identity. Results are stored once per identity, so importing a file again stores
        nothing new (`duplicates`). Failures apply only while the export still holds the job.
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/BatchResults'
      responses:
        '200':
          description: What the import did.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ImportAnswer'
              example:
                stored: 98
                duplicates: 0
                failed: 2
                ignored: 0
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '409':
          description: 'A result from another engine version (`field`: its `provenance.engine.version`).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          $ref: '#/components/responses/ResultPayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'

  /api/slurm/pilots:
    description: 'Other methods answer 405 (`Allow: POST`).'
    post:
      tags: [slurm]
      operationId: submitPilots
      summary: Submit pilot workers as one Slurm job array
      description: |
        Runs `sbatch --array=1-K%M` (argument vector, no shell) of identical pilots: each is
        `dilatancy-worker --exit-when-idle --time-budget-s B` (B: the time limit less
        max(20 s, min(300 s, 10 %))) pointed at `server`, reading the token from
        `DB_DIR/slurm/token` (0600). Scripts and logs in `DB_DIR/slurm/`. 502 when sbatch
        fails (its message).
      security:
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/PilotRequest'
            example:
              pilots: 20
              concurrent: 8
              time_limit: '4:00:00'
              partition: compute
      responses:
        '201':
          description: Submitted.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PilotsSubmitted'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '500':
          $ref: '#/components/responses/InternalError'
        '502':
          description: sbatch failed or is not installed.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'

  /api/slurm/pilots/{array_job_id}:
    description: 'Other methods answer 405 (`Allow: GET, HEAD`).'
    parameters:
      - $ref: '#/components/parameters/ArrayJobId'
    get:
      tags: [slurm]
      operationId: getPilots
      summary: The array's tasks, from scontrol
      description: |
        `scontrol -o show job ID`: finished tasks stay listed for slurmctld's MinJobAge
        (300 s by default), then 404. Tasks still pending may be one record (`12_[3-8%2]`).
      responses:
        '200':
          description: The tasks.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PilotsState'
        '404':
          $ref: '#/components/responses/NotFound'
        '502':
          description: scontrol failed.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'

  /api/slurm/pilots/{array_job_id}/cancel:
    description: 'Other methods answer 405 (`Allow: POST`).'
    parameters:
      - $ref: '#/components/parameters/ArrayJobId'
    post:
      tags: [slurm]
      operationId: cancelPilots
      summary: scancel the array
      description: |
        Pending tasks go; running pilots get SIGTERM and release their job to the queue
        (uncounted); a pilot killed outright costs its job's lease.
      security:
        - bearerAuth: []
      responses:
        '200':
          description: Cancelled.
          content:
            application/json:
              schema:
                type: object
                required: [array_job_id, cancelled]
                properties:
                  array_job_id:
                    type: string
                  cancelled:
                    type: boolean
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '502':
          description: scancel failed.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'

components:
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: |
        The server's token (`--token T` or `DILATANCY_TOKEN`) as `Authorization: Bearer T`,
        required on every POST and PATCH when the server has a token; GETs are open.

  parameters:
    ArrayJobId:
      name: array_job_id
      in: path
      required: true
      description: A Slurm array job id (digits).
      schema:
        type: string
        pattern: '^[0-9]{1,18}$'
    SweepId:
      name: id
      in: path
      required: true
      description: A sweep id (decimal digits).
      schema:
        type: integer
        format: int64
        minimum: 0
    JobId:
      name: id
      in: path
      required: true
      description: A job id (decimal digits).
      schema:
        type: integer
        format: int64
        minimum: 0
    Limit:
      name: limit
      in: query
      required: false
      description: Rows per page.
      schema:
        type: integer
        minimum: 1
        maximum: 10000
        default: 100
    Offset:
      name: offset
      in: query
      required: false
      description: Rows to skip.
      schema:
        type: integer
        minimum: 0
        maximum: 1000000000
        default: 0
    FilterPressure:
      name: pressure
      in: query
      required: false
      description: Only rows whose pressure equals this within a relative 1e-9 (a finite number).
      schema:
        type: number
    FilterMu:
      name: mu
      in: query
      required: false
      description: Only rows whose mu equals this within a relative 1e-9 (a finite number).
      schema:
        type: number
    FilterGamma:
      name: gamma
      in: query
      required: false
      description: Only rows whose gamma equals this within a relative 1e-9 (a finite number).
      schema:
        type: number
    FilterGammaMin:
      name: gamma_min
      in: query
      required: false
      description: Only rows with gamma >= this (relative tolerance 1e-9; a finite number).
      schema:
        type: number
    FilterGammaMax:
      name: gamma_max
      in: query
      required: false
      description: Only rows with gamma <= this (relative tolerance 1e-9; a finite number).
      schema:
        type: number
    FilterSweep:
      name: sweep
      in: query
      required: false
      description: |
        Only the done jobs of this sweep (one row per job, reused results included). 404 when
        no such sweep exists.
      schema:
        type: integer
        format: int64
        minimum: 1
        maximum: 9223372036854775807

  responses:
    BadRequest:
      description: Bad input; `field` names the offending value.
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: 'gamma[2]: must be in [0, 1], got 3'
            field: gamma[2]
    Unauthorized:
      description: The server has a token and the request does not carry it.
      headers:
        WWW-Authenticate:
          description: Always `Bearer`.
          schema:
            type: string
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: 'this server needs its token: Authorization: Bearer <token>'
            field: Authorization
    NotFound:
      description: |
        No such id (`field: "id"`), or no such route (`field: null`).
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: no sweep 42
            field: id
    MethodNotAllowed:
      description: |
        A known path with a method it does not answer. Not tied to any one operation: every
        path answers it for the methods it lacks (GET, POST, PUT, PATCH, DELETE, OPTIONS).
      headers:
        Allow:
          description: The path's methods, e.g. `GET, HEAD, POST`.
          schema:
            type: string
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: 'DELETE is not allowed on /api/sweeps/3; allowed: GET, HEAD, PATCH'
            field: null
    PayloadTooLarge:
      description: |
        The request body is over 1 MiB, this route's limit (`field: "body"`). A body over
        64 MiB is refused before the route runs, with `request body over 64 MiB`.
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          examples:
            over_route_limit:
              value:
                error: request body over 1 MiB
                field: body
            over_server_limit:
              value:
                error: request body over 64 MiB
                field: body
    ResultPayloadTooLarge:
      description: |
        The request body is over 64 MiB (`kMaxResultBytes`), the worker result route's limit
        (`field: "body"`).
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: request body over 64 MiB
            field: body
    InternalError:
      description: 'A bug (`field: null`); the message starts with `internal error`.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: 'internal error: database is locked'
            field: null

  schemas:
    ExportRequest:
      type: object
      additionalProperties: false
      required: [limit, lease_s]
      properties:
        limit:
          type: integer
          minimum: 1
          maximum: 100000
        lease_s:
          type: number
          minimum: 60
          maximum: 2592000
          description: Seconds the batch has to bring its results back (30 days at most).
        sweep:
          type: integer
          format: int64
          description: Only this sweep's jobs (404 when unknown).

    Batch:
      type: object
      required: [format, version, export_id, created_at, lease_expires, engine_version, jobs]
      properties:
        format:
          type: string
          enum: [dilatancy-batch]
        version:
          type: integer
          enum: [1]
        export_id:
          type: integer
          format: int64
        created_at:
          type: number
        lease_expires:
          type: number
        engine_version:
          type: string
          description: dilatancy-run refuses a batch for another engine version.
        jobs:
          type: array
          items:
            type: object
            required: [job_id, attempt, identity, params]
            properties:
              job_id:
                type: integer
                format: int64
              attempt:
                type: integer
              identity:
                type: string
              params:
                $ref: '#/components/schemas/EngineParams'

    BatchResults:
      type: object
      additionalProperties: false
      required: [format, version, export_id]
      description: What `dilatancy-run --batch FILE --out RESULTS` writes.
      properties:
        format:
          type: string
          enum: [dilatancy-results]
        version:
          type: integer
          enum: [1]
        export_id:
          type: integer
          format: int64
        results:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [job_id, result, provenance]
            properties:
              job_id:
                type: integer
                format: int64
              attempt:
                type: integer
              result:
                type: object
                additionalProperties: true
                description: The engine's result (`EngineResult`), its `params` included.
              provenance:
                type: object
                additionalProperties: true
                description: '`{"host", "started_at", "finished_at", "wall_time_s", "engine"}` as a worker sends it.'
              snapshot:
                type: object
                nullable: true
                additionalProperties: true
        failures:
          type: array
          items:
            type: object
            required: [job_id, attempt, error, retryable]
            properties:
              job_id:
                type: integer
                format: int64
              attempt:
                type: integer
              error:
                type: object
                additionalProperties: true
              retryable:
                type: boolean

    ImportAnswer:
      type: object
      required: [stored, duplicates, failed, ignored]
      properties:
        stored:
          type: integer
          description: Results stored now.
        duplicates:
          type: integer
          description: Results whose identity already had one (an import repeated, or computed elsewhere).
        failed:
          type: integer
          description: Failures applied (requeued when retryable and attempts are left, else failed).
        ignored:
          type: integer
          description: Failures for jobs the export no longer holds.

    PilotRequest:
      type: object
      additionalProperties: false
      required: [pilots, time_limit]
      properties:
        pilots:
          type: integer
          minimum: 1
          maximum: 10000
          description: K, the array's tasks.
        concurrent:
          type: integer
          minimum: 1
          description: M, at most this many at once (`%M`), at most K; default K.
        time_limit:
          type: string
          description: Each pilot's limit in Slurm's forms M, M:S, H:M:S, D-H, D-H:M, D-H:M:S; 1 minute to 365 days.
        partition:
          type: string
          pattern: '^[A-Za-z0-9_.-]{1,64}$'
        account:
          type: string
          pattern: '^[A-Za-z0-9_.-]{1,64}$'
        cpus_per_task:
          type: integer
          minimum: 1
          maximum: 1024
          description: Default 1 (the engine runs on one core).
        server:
          type: string
          description: The server as compute nodes reach it; default the server's `--public-url`.

    PilotsSubmitted:
      type: object
      required: [array_job_id, pilots, concurrent, time_limit_s, server, script, url]
      properties:
        array_job_id:
          type: string
        pilots:
          type: integer
        concurrent:
          type: integer
        time_limit_s:
          type: number
        server:
          type: string
        script:
          type: string
          description: The batch script (it holds no token).
        url:
          type: string

    PilotsState:
      type: object
      required: [array_job_id, tasks, counts]
      properties:
        array_job_id:
          type: string
        tasks:
          type: array
          items:
            type: object
            required: [job_id, state, node, run_time, reason]
            properties:
              job_id:
                type: string
                description: '`12_3`, or `12_[4-8%2]` for tasks pending as one record.'
              state:
                type: string
                description: Slurm's JobState (PENDING, RUNNING, COMPLETED, CANCELLED, TIMEOUT, ...).
              node:
                type: string
              run_time:
                type: string
              reason:
                type: string
        counts:
          type: object
          additionalProperties:
            type: integer
          description: Tasks per state.

    Error:
      type: object
      description: The one error shape of every non-2xx answer.
      required: [error, field]
      properties:
        error:
          type: string
          description: 'What is wrong; for a bad field, `FIELD: message`.'
        field:
          type: string
          nullable: true
          description: |
            The dotted/indexed path of the offending value in the request (JSON key, query
            parameter or path segment: `gamma[2]`, `params.dt`, `seeds`, `limit`, `id`,
            `body`, `Authorization`), or null when no single field is at fault.
      example:
        error: 'gamma[2]: must be in [0, 1], got 3'
        field: gamma[2]

    EngineInfo:
      type: object
      description: What built the engine.
      required: [version, git_commit, build_type]
      properties:
        version:
          type: string
          description: Engine version; part of every job's identity.
          example: 0.1.0
        git_commit:
          type: string
          description: '`unknown` when built outside a git checkout.'
        build_type:
          type: string
          description: CMake build type, `-native` appended for native-tuned builds.
          example: Release

    Health:
      type: object
      required: [ok, engine, workers, lease_s, max_attempts, max_jobs_per_sweep]
      properties:
        ok:
          type: boolean
          enum: [true]
        engine:
          $ref: '#/components/schemas/EngineInfo'
        workers:
          type: object
          required: [local, active]
          properties:
            local:
              type: integer
              minimum: 0
              description: Local workers the server supervises (`--workers`).
            active:
              type: integer
              minimum: 0
              description: Distinct workers that claimed, heartbeated or delivered within one lease.
        lease_s:
          type: number
          minimum: 1
          maximum: 86400
          description: A claim's lease in seconds (`--lease-s`).
        max_attempts:
          type: integer
          minimum: 1
          description: Claims of a job before it fails (`--max-attempts`).
        max_jobs_per_sweep:
          type: integer
          enum: [100000]
          description: The cap on the jobs one sweep may expand to.

    EngineParams:
      type: object
      description: |
        Every engine parameter (the engine's ParamSpec keys), as a preset, a job or a claim
        carries them: the canonical parameters. Integers are written as integers.
      required: [n, pressure, gamma, frequency, mu, dt, transient_cycles, measured_cycles,
                 phi_ini, seed, skin, samples_per_cycle, growth_steps, relax_max_steps]
      properties:
        n:
          type: integer
          format: int32
          minimum: 4
          maximum: 1000000
          multipleOf: 4
          description: number of bulk disks, a multiple of 4
        pressure:
          type: number
          minimum: 1.0e-7
          maximum: 0.1
          description: 'confining pressure P/kn (paper: 2e-5 to 2e-3)'
        gamma:
          type: number
          minimum: 0
          maximum: 1
          description: 'strain amplitude gamma_0,eff = 2A/L0 (paper: 1e-6 to 1; 0: no shear)'
        frequency:
          type: number
          minimum: 1.0e-7
          maximum: 0.1
          description: 'oscillation frequency Omega/(2 pi) in units of sqrt(kn/m0) (paper: 1e-4)'
        mu:
          type: number
          minimum: 0
          maximum: 10
          description: 'Coulomb friction coefficient (paper: 0 to 1)'
        dt:
          type: number
          minimum: 0
          exclusiveMinimum: true
          maximum: 1
          description: time step in units of sqrt(m0/kn), below the stability limit
        transient_cycles:
          type: integer
          format: int32
          minimum: 0
          maximum: 100000
          description: shear cycles before measuring (N_ini)
        measured_cycles:
          type: integer
          format: int32
          minimum: 1
          maximum: 100000
          description: measured shear cycles
        phi_ini:
          type: number
          minimum: 0.3
          maximum: 0.9
          description: area fraction reached by growth before the pressure acts
        seed:
          type: integer
          format: int64
          minimum: 0
          maximum: 9007199254740992
          description: random seed of the placement
        skin:
          type: number
          minimum: 0.01
          maximum: 1
          description: Verlet-list skin in units of d0
        samples_per_cycle:
          type: integer
          format: int32
          minimum: 1
          maximum: 100000
          description: samples of the series per shear cycle
        growth_steps:
          type: integer
          format: int64
          minimum: 100
          maximum: 1000000000
          description: steps over which the disks grow to their final diameters
        relax_max_steps:
          type: integer
          format: int64
          minimum: 1000
          maximum: 10000000000
          description: most steps the relaxation under pressure may take
        growth_friction:
          type: integer
          enum: [0, 1]
          description: '1: friction mu acts during the growth to phi_ini; 0: frictionless growth (issue 14)'
        relax_friction:
          type: integer
          enum: [0, 1]
          description: '1: friction mu acts during the relaxation under pressure; 0: frictionless'
        relax_min_steps:
          type: integer
          format: int64
          minimum: 0
          maximum: 10000000000
          description: fewest steps the relaxation under pressure takes before it may stop
        phi_ini_region:
          type: integer
          enum: [0, 1, 2]
          description: 'what phi_ini counts: 0 = eq. (10), bulk and N_w wall disks over L0 Ly; 1 = bulk disks over L0 Ly; 2 = bulk disks over the strip they reach, L0 (Ly - d0) (issue 29)'
        damping_velocity:
          type: integer
          enum: [0, 1]
          description: 'the velocity the dashpots see: 0 = v + (dt/2) a, at the time of the positions; 1 = the stored v (plain symplectic Euler) (issue 29)'
        slip_rule:
          type: integer
          enum: [0, 1]
          description: 'a sliding contact: 0 = the spring reset to the Coulomb limit (Luding 2008); 1 = the force capped, the spring kept (eq. (9) literally) (issue 29)'
        pressure_ramp_steps:
          type: integer
          format: int64
          minimum: 0
          maximum: 10000000000
          description: 'how P is applied: 0 = in full from the relaxation''s first step; K = rising linearly from 0 to P over the relaxation''s first K steps, which the relaxation does not end before (issue 29); at most relax_max_steps'
        wall_damping:
          type: number
          minimum: 0
          maximum: 1000000
          description: 'xi_d of eq. (2), the walls'' damping in units of sqrt(m0 kn) (paper: xi_d = xi_n = 1) (issue 29)'
        normal_law:
          type: integer
          enum: [0, 1]
          description: 'the contact law (issue 30), stored as its value: 0 = linear_dashpot, eq. (8)-(9), the paper''s; 1 = hertz_material, Hertz with Mindlin friction (LAMMPS pair granular hertz/material + mindlin). Requests may give it by name.'
        youngs_modulus:
          type: number
          exclusiveMinimum: 0.001
          maximum: 1000000000
          description: 'E of hertz_material, in kn/d0 (read only with normal_law 1)'
        poisson_ratio:
          type: number
          exclusiveMinimum: -1
          maximum: 0.5
          description: 'Poisson''s ratio of hertz_material (read only with normal_law 1)'
        hertz_damping:
          type: number
          minimum: 0
          maximum: 1000000
          description: 'eta_n0 of hertz_material''s viscoelastic damping -eta_n0 m* a v_n (read only with normal_law 1)'
        hertz_x_gamma:
          type: number
          minimum: 0
          maximum: 1000
          description: 'x_gamma of mindlin: the tangential damping x_gamma eta_n0 m* a (read only with normal_law 1)'
      example:
        n: 2000
        pressure: 0.002
        gamma: 0.01
        frequency: 0.0002
        mu: 1
        dt: 0.05
        transient_cycles: 5
        measured_cycles: 5
        phi_ini: 0.82
        seed: 1
        skin: 0.15
        samples_per_cycle: 50
        growth_steps: 20000
        relax_max_steps: 2000000
        max_overlap: 0.25
        growth_friction: 0
        relax_friction: 1
        relax_min_steps: 0
        phi_ini_region: 0
        damping_velocity: 0
        slip_rule: 0
        pressure_ramp_steps: 0
        wall_damping: 1
        normal_law: 0
        youngs_modulus: 50
        poisson_ratio: 0.3
        hertz_damping: 110
        hertz_x_gamma: 1

    SweepParams:
      type: object
      additionalProperties: false
      description: |
        Engine parameters overriding the preset's: every ParamSpec key except the swept ones
        (`pressure`, `gamma`, `mu`, `seed` are 400 here: give them as the sweep's `pressure`,
        `gamma`, `mu`, `seeds`). Values must be numbers (integers where marked; `5.0` counts as
        an integer), or, for `normal_law`, the law's name. Unknown keys are 400 (`field: "params.KEY"`). Constraints between fields
        are checked per job: `dt` below the stability limit of the stiffest contact for the
        job's mu, `1/(frequency*dt) >= 20` steps per cycle, `samples_per_cycle` at most the
        steps per cycle, at most 1e13 shear steps in all.
      properties:
        n:
          type: integer
          format: int32
          minimum: 4
          maximum: 1000000
          multipleOf: 4
          description: 'number of bulk disks, a multiple of 4 (engine default 4000)'
        frequency:
          type: number
          minimum: 1.0e-7
          maximum: 0.1
          description: 'oscillation frequency Omega/(2 pi) in units of sqrt(kn/m0) (paper: 1e-4; engine default 1e-4)'
        dt:
          type: number
          minimum: 0
          exclusiveMinimum: true
          maximum: 1
          description: 'time step in units of sqrt(m0/kn), below the stability limit (engine default 0.05)'
        transient_cycles:
          type: integer
          format: int32
          minimum: 0
          maximum: 100000
          description: 'shear cycles before measuring (N_ini) (engine default 10)'
        measured_cycles:
          type: integer
          format: int32
          minimum: 1
          maximum: 100000
          description: 'measured shear cycles (engine default 10)'
        phi_ini:
          type: number
          minimum: 0.3
          maximum: 0.9
          description: 'area fraction reached by growth before the pressure acts (engine default 0.82)'
        skin:
          type: number
          minimum: 0.01
          maximum: 1
          description: 'Verlet-list skin in units of d0 (engine default 0.15)'
        samples_per_cycle:
          type: integer
          format: int32
          minimum: 1
          maximum: 100000
          description: 'samples of the series per shear cycle (engine default 100)'
        growth_steps:
          type: integer
          format: int64
          minimum: 100
          maximum: 1000000000
          description: 'steps over which the disks grow to their final diameters (engine default 20000)'
        relax_max_steps:
          type: integer
          format: int64
          minimum: 1000
          maximum: 10000000000
          description: 'most steps the relaxation under pressure may take (engine default 2000000)'
        growth_friction:
          type: integer
          enum: [0, 1]
          description: '1: friction mu acts during the growth (engine default 0)'
        relax_friction:
          type: integer
          enum: [0, 1]
          description: '1: friction mu acts during the relaxation under pressure (engine default 1)'
        relax_min_steps:
          type: integer
          format: int64
          minimum: 0
          maximum: 10000000000
          description: 'fewest steps of the relaxation under pressure (engine default 0)'
        phi_ini_region:
          type: integer
          enum: [0, 1, 2]
          description: 'what phi_ini counts (engine default 0: eq. (10) with the wall term)'
        damping_velocity:
          type: integer
          enum: [0, 1]
          description: 'the velocity the dashpots see (engine default 0: v + (dt/2) a)'
        slip_rule:
          type: integer
          enum: [0, 1]
          description: 'a sliding contact (engine default 0: the spring reset to the Coulomb limit)'
        pressure_ramp_steps:
          type: integer
          format: int64
          minimum: 0
          maximum: 10000000000
          description: 'how P is applied (engine default 0: in full at once)'
        wall_damping:
          type: number
          minimum: 0
          maximum: 1000000
          description: 'the walls'' damping xi_d (engine default 1)'
        normal_law:
          oneOf:
            - type: string
              enum: [linear_dashpot, hertz_material]
            - type: integer
              enum: [0, 1]
          description: 'the contact law, by name or value (engine default linear_dashpot = 0; hertz_material = 1 refuses slip_rule 1 and holds dt to its own limit at each job''s pressure)'
        youngs_modulus:
          type: number
          exclusiveMinimum: 0.001
          maximum: 1000000000
          description: 'E of hertz_material (engine default 50)'
        poisson_ratio:
          type: number
          exclusiveMinimum: -1
          maximum: 0.5
          description: 'nu of hertz_material (engine default 0.3)'
        hertz_damping:
          type: number
          minimum: 0
          maximum: 1000000
          description: 'eta_n0 of hertz_material (engine default 110)'
        hertz_x_gamma:
          type: number
          minimum: 0
          maximum: 1000
          description: 'x_gamma of mindlin (engine default 1)'
      example:
        n: 400

    LogRange:
      type: object
      additionalProperties: false
      required: [log]
      description: |
        `{"log": [from, to, n]}`: n values spaced geometrically from `from` to `to`, both ends
        exactly as given. `from > 0` and `to > 0` (400 `field: AXIS.log`), both within the
        parameter's range (`AXIS.log[0]`, `AXIS.log[1]`), n an integer in [1, 10000]
        (`AXIS.log[2]`).
      properties:
        log:
          type: array
          minItems: 3
          maxItems: 3
          items:
            type: number
            minimum: 0
            exclusiveMinimum: true
      example:
        log: [0.0001, 0.1, 4]

    LinearRange:
      type: object
      additionalProperties: false
      required: [linear]
      description: |
        `{"linear": [from, to, n]}`: n evenly spaced values from `from` to `to`, both ends
        exactly as given; both within the parameter's range (`AXIS.linear[0]`,
        `AXIS.linear[1]`), n an integer in [1, 10000] (`AXIS.linear[2]`).
      properties:
        linear:
          type: array
          minItems: 3
          maxItems: 3
          items:
            type: number
      example:
        linear: [0, 1, 5]

    PressureAxis:
      description: |
        The swept pressures: a list (1 to 10000 values, each in [1e-7, 0.1]; errors name
        `pressure[i]`), a log range or a linear range. Absent: the preset's single value.
      oneOf:
        - type: array
          minItems: 1
          maxItems: 10000
          items:
            type: number
            minimum: 1.0e-7
            maximum: 0.1
        - $ref: '#/components/schemas/LogRange'
        - $ref: '#/components/schemas/LinearRange'
      example: [0.002]

    GammaAxis:
      description: |
        The swept strain amplitudes: a list (1 to 10000 values, each in [0, 1]; errors name
        `gamma[i]`), a log range (ends in (0, 1]) or a linear range. Absent: the preset's
        single value.
      oneOf:
        - type: array
          minItems: 1
          maxItems: 10000
          items:
            type: number
            minimum: 0
            maximum: 1
        - $ref: '#/components/schemas/LogRange'
        - $ref: '#/components/schemas/LinearRange'
      example:
        log: [0.0001, 0.1, 4]

    MuAxis:
      description: |
        The swept friction coefficients: a list (1 to 10000 values, each in [0, 10]; errors
        name `mu[i]`), a log range (ends in (0, 10]) or a linear range. Absent: the preset's
        single value.
      oneOf:
        - type: array
          minItems: 1
          maxItems: 10000
          items:
            type: number
            minimum: 0
            maximum: 10
        - $ref: '#/components/schemas/LogRange'
        - $ref: '#/components/schemas/LinearRange'
      example: [0.5, 1]

    Seeds:
      description: |
        A count k (seeds 1..k, k an integer in [1, 10000]) or a list of 1 to 10000 seeds, each
        an integer in [0, 9007199254740992] (errors name `seeds[i]`). Default 1.
      oneOf:
        - type: integer
          minimum: 1
          maximum: 10000
        - type: array
          minItems: 1
          maxItems: 10000
          items:
            type: integer
            format: int64
            minimum: 0
            maximum: 9007199254740992
      default: 1
      example: [1, 7, 9]

    SweepRequest:
      type: object
      additionalProperties: false
      required: [name]
      description: |
        A sweep: only these keys (any other is 400 with `field` = the key). The product
        pressure x gamma x mu x seeds, duplicates dropped, at most 100000 jobs. `goal` and
        `study` exclude each other (400 `field: "goal"`).
      properties:
        name:
          type: string
          minLength: 1
          maxLength: 200
          description: 1 to 200 characters (counted in UTF-8 bytes).
        pressure:
          $ref: '#/components/schemas/PressureAxis'
        gamma:
          $ref: '#/components/schemas/GammaAxis'
        mu:
          $ref: '#/components/schemas/MuAxis'
        seeds:
          $ref: '#/components/schemas/Seeds'
        preset:
          type: string
          enum: [draft, standard, paper]
          default: standard
          description: 'The named parameter set the sweep starts from (400 `field: "preset"` when unknown).'
        params:
          $ref: '#/components/schemas/SweepParams'
        priority:
          type: integer
          minimum: -1000000
          maximum: 1000000
          default: 0
          description: Higher runs first. A whole-valued float such as `5.0` is accepted here.
        description:
          type: string
          maxLength: 10000
          description: 'What the sweep is for (400 `field: "description"` when over 10000 characters).'
        tags:
          type: array
          maxItems: 32
          uniqueItems: true
          items:
            type: string
            pattern: '^[A-Za-z0-9][A-Za-z0-9._:+/-]{0,63}$'
          description: 'Labels to find it by (`GET /api/sweeps?tag=`); 400 names the tag (`tags[2]`).'
        study:
          $ref: '#/components/schemas/StudySpec'
        goal:
          $ref: '#/components/schemas/Goal'
      example:
        name: demo
        pressure: [0.002]
        gamma: {log: [0.0001, 0.1, 4]}
        mu: {linear: [0.5, 1, 2]}
        seeds: [1, 7, 9]
        preset: draft
        params: {n: 400}
        priority: 0

    SweepPatch:
      type: object
      additionalProperties: false
      minProperties: 1
      description: Any of priority, description and tags; what is not named stays. All are checked before anything is written.
      properties:
        description:
          type: string
          maxLength: 10000
          description: The new description.
        tags:
          type: array
          maxItems: 32
          uniqueItems: true
          items:
            type: string
            pattern: '^[A-Za-z0-9][A-Za-z0-9._:+/-]{0,63}$'
          description: 'Labels to find it by (`GET /api/sweeps?tag=`); 400 names the tag (`tags[2]`).'

        priority:
          type: integer
          minimum: -1000000
          maximum: 1000000
          description: |
            The new priority: a whole number in [-1000000, 1000000]; a whole-valued float such
            as `5.0` is accepted, as by POST `/api/sweeps`. Out of range, fractional or not a
            number: 400 (`field: "priority"`).

    StudySpec:
      type: object
      additionalProperties: false
      required: [knobs]
      description: |
        Makes the sweep an accuracy–cost study (issue 7; not with `seeds`, 400 `field:
        "seeds"`): the product pressure x mu x gamma gives its reference points; around each,
        every knob varies alone over its values, the other parameters at the sweep's base
        (preset + params, seed 1); every listed preset runs at each reference point with its own
        settings. Jobs shared by several points (the base lies on every knob's curve) run once.
        Jobs are queued longest first. Errors name `study.knobs.KNOB[i]`, `study.presets[i]`,
        `study.reference_preset`; a value above dt's stability bound, not a multiple of 4 for
        `n`, or given twice is 400.
      properties:
        knobs:
          type: object
          additionalProperties: false
          minProperties: 1
          description: |
            Parameter knobs take an axis (a list, `{"log": [a, b, n]}`, `{"linear": [a, b, n]}`),
            each value within the parameter's range; `seeds` takes a count k (1 … k) or a list of
            counts, each count's point averaging seeds 1 … k. Each knob's errors are measured
            against its accurate end: the smallest dt and frequency, the largest n, cycle counts
            and seeds count.
          properties:
            dt: {$ref: '#/components/schemas/StudyAxis'}
            frequency: {$ref: '#/components/schemas/StudyAxis'}
            n: {$ref: '#/components/schemas/StudyAxis'}
            transient_cycles: {$ref: '#/components/schemas/StudyAxis'}
            measured_cycles: {$ref: '#/components/schemas/StudyAxis'}
            seeds:
              oneOf:
                - {type: integer, minimum: 1, maximum: 1000}
                - {type: array, minItems: 1, items: {type: integer, minimum: 1, maximum: 1000}}
        presets:
          type: array
          uniqueItems: true
          items: {type: string, enum: [draft, standard, paper]}
        reference_preset:
          type: string
          description: 'One of `presets`, the reference of the others'' errors; default `paper` when listed, else the last.'
      example:
        knobs: {dt: [0.01, 0.02, 0.05], frequency: {log: [0.01, 0.0001, 3]}, n: [248, 1000, 4000], seeds: [1, 2, 4, 8]}
        presets: [draft, standard, paper]

    StudyAxis:
      oneOf:
        - type: array
          minItems: 1
          maxItems: 10000
          items: {type: number}
        - type: object
          additionalProperties: false
          required: [log]
          properties: {log: {type: array, minItems: 3, maxItems: 3, items: {type: number}}}
        - type: object
          additionalProperties: false
          required: [linear]
          properties: {linear: {type: array, minItems: 3, maxItems: 3, items: {type: number}}}

    StudyPoint:
      type: object
      description: |
        One setting of a study at one reference point: a knob at a value, or a preset. δφ is
        the mean over its runs (a `seeds` point: seeds 1 … k); its standard error is between
        the runs when there are several, else the run's own. `error` = |δφ − δφ_ref|, the
        reference being the knob's accurate end (a preset: the reference preset) at the same
        reference point; `combined_se` = sqrt(se² + se_ref²), `z` = error / combined_se,
        `significant` = error > 2 combined_se. Null where a value is not known yet, and for the
        reference itself (`is_reference`). `cpu_s`, `wall_s`: the sums over the point's runs.
      required: [reference, knob, value, preset, jobs, done, delta_phi, delta_phi_se, runs, cpu_s,
                 wall_s, is_reference, reference_delta_phi, reference_delta_phi_se, error,
                 combined_se, z, significant]
      properties:
        reference: {type: integer, minimum: 0}
        knob: {type: string, enum: [dt, frequency, n, transient_cycles, measured_cycles, seeds, preset]}
        value: {type: number, nullable: true}
        preset: {type: string, nullable: true}
        jobs: {type: integer}
        done: {type: integer}
        delta_phi: {type: number, nullable: true}
        delta_phi_se: {type: number, nullable: true}
        runs: {type: integer, description: 'Done runs with a finite δφ.'}
        cpu_s: {type: number, nullable: true}
        wall_s: {type: number, nullable: true}
        is_reference: {type: boolean}
        reference_delta_phi: {type: number, nullable: true}
        reference_delta_phi_se: {type: number, nullable: true}
        error: {type: number, nullable: true}
        combined_se: {type: number, nullable: true}
        z: {type: number, nullable: true}
        significant: {type: boolean, nullable: true}

    StudyAnalysis:
      type: object
      required: [sweep_id, name, state, references, jobs, jobs_finished, complete, significant_z,
                 reference_preset, points, presets, calibration]
      properties:
        sweep_id: {type: integer, format: int64}
        name: {type: string}
        state: {$ref: '#/components/schemas/SweepState'}
        references:
          type: array
          items:
            type: object
            required: [index, pressure, gamma, mu]
            properties:
              index: {type: integer}
              pressure: {type: number}
              gamma: {type: number}
              mu: {type: number}
        jobs: {type: integer, description: Distinct jobs of the study.}
        jobs_finished: {type: integer}
        complete: {type: boolean}
        significant_z: {type: number, description: '2: the threshold of `significant`.'}
        reference_preset: {type: string, nullable: true}
        points:
          type: array
          items: {$ref: '#/components/schemas/StudyPoint'}
        presets:
          type: array
          description: |
            Per preset: CPU and wall seconds per job (means over its reference points); `error`
            the largest over the reference points of its distance to the reference preset, with
            that comparison's `combined_se`; `significant` whether any was; for the reference
            preset itself `error` is null and `max_delta_phi_se` (the largest standard error of
            its δφ) is its figure.
          items:
            type: object
            required: [name, is_reference, jobs_done, cpu_s_per_job, wall_s_per_job, error, combined_se,
                       references_compared, significant, max_delta_phi_se]
            properties:
              name: {type: string}
              is_reference: {type: boolean}
              jobs_done: {type: integer}
              cpu_s_per_job: {type: number, nullable: true}
              wall_s_per_job: {type: number, nullable: true}
              error: {type: number, nullable: true}
              combined_se: {type: number, nullable: true}
              references_compared: {type: integer}
              significant: {type: boolean, nullable: true}
              max_delta_phi_se: {type: number, nullable: true}
        calibration:
          type: object
          description: 'The cost model''s fit: CPU ns per estimated particle-step (dilatancy::model_cost), the median over the distinct done jobs and the cost-weighted Σ CPU / Σ particle-steps, with (frictional) and without friction; null where none.'
          properties:
            frictional:
              type: object
              nullable: true
              properties: {ns_per_particle_step: {type: number}, weighted_ns_per_particle_step: {type: number}, jobs: {type: integer}}
            frictionless:
              type: object
              nullable: true
              properties: {ns_per_particle_step: {type: number}, weighted_ns_per_particle_step: {type: number}, jobs: {type: integer}}

    Goal:
      type: object
      additionalProperties: false
      description: |
        What "good enough" means for an adaptive sweep or campaign (issue 18; API.md,
        "Adaptive sweeps"): the grid is round 0, and whenever none of the sweep's jobs is
        queued or running the server plans the next round from every job's δφ, until the goal
        is met, the budget is spent or a cap is reached. Only these keys (any other is 400 with
        `field: "goal.KEY"`); a key set to null is not set, as one left out. At least one of
        `delta_phi_error` and `gamma_resolution` (400 `field: "goal"` otherwise, and for a goal
        that is not an object, null included). A value out of its range is 400 naming
        `goal.KEY` and the range. Integers are read as `priority` is: a whole-valued float
        such as `12.0` is accepted.
      properties:
        delta_phi_error:
          type: number
          nullable: true
          minimum: 0
          exclusiveMinimum: true
          maximum: 1
          description: |
            The between-seed standard error of δφ (sd/√n over seeds) every point must reach, in
            (0, 1]: seeds are added where it is larger, up to `max_seeds`. Needs at least 2
            seeds in the grid (400 `field: "seeds"`). Also the floor below which a δφ counts as
            no sign (unset: 1 % of the curve's largest |δφ|). Null or absent: not set (no seeds
            are added for precision; a point whose δφ came from fewer than 2 seeds still gets
            seeds).
        gamma_resolution:
          type: number
          nullable: true
          minimum: 1.01
          maximum: 1000000
          description: |
            The factor of gamma (γ0,eff) within which γ_c, the onset of dilatancy, and the γ of
            δφ_max are located, in [1.01, 1e6]: a bracket wider than it gets its geometric
            midpoint (rounded to 4 significant digits). A sweep needs at least 2 values of
            gamma above 0 (400 `field: "gamma"`). Null or absent: not set (no gamma is
            inserted).
        budget_cpu_s:
          type: number
          nullable: true
          minimum: 0
          exclusiveMinimum: true
          maximum: 1000000000000
          description: |
            CPU seconds the sweep may spend on the results its own jobs compute (a reused
            result costs nothing), in (0, 1e12]; it must cover the initial grid's estimate (400
            `field: "goal.budget_cpu_s"`). Decisions are taken in their order of priority while
            their estimated cost fits what is left (a job is expected to cost at most 1.2 x the
            dearest result the sweep has computed; before it has one, its mean estimate scaled
            by this server's recent CPU time against the estimates). Null or absent: no budget.
        max_seeds:
          type: integer
          nullable: true
          minimum: 2
          maximum: 1000
          default: 12
          description: 'The most seeds a point may reach, 2..1000; a goal that needs more stops with `cap`. Null or absent: 12.'
        z:
          type: number
          nullable: true
          minimum: 0
          exclusiveMinimum: true
          maximum: 10
          default: 2
          description: 'The significance, in between-seed standard errors, of a sign of δφ (mean ± z se), in (0, 10]. Null or absent: 2.'
        max_rounds:
          type: integer
          nullable: true
          minimum: 1
          maximum: 200
          default: 20
          description: 'The most rounds after the grid, 1..200; the round after the last stops with `cap`. Null or absent: 20.'
      example:
        delta_phi_error: 0.0002
        gamma_resolution: 1.26
        budget_cpu_s: 20000

    RefinementState:
      type: string
      enum: [refining, stopped]
      description: '`refining` while the latest round''s outcome is `batch` (its jobs run, or the next round is being planned); `stopped` once a round stopped the refinement.'

    RefinementOutcome:
      type: string
      enum: [batch, goal, budget, cap, cancelled]
      description: |
        A round's outcome: `batch` (it added jobs, or is the grid: the refinement goes on);
        or why the refinement stopped: `goal` (nothing left to do), `budget` (the next decision
        does not fit the budget), `cap` (the goal needs more than `max_seeds` somewhere, or
        `max_rounds` ran out), `cancelled` (jobs of the sweep were cancelled).

    RefinementStatus:
      type: object
      description: |
        An adaptive sweep's refinement in a sweep summary (`Sweep.refinement`), and at the top
        of `GET /api/sweeps/{id}/refinement`: its latest round. While `refining` the sweep's
        `state` is `running` (once any job has run), also between rounds.
      required: [round, state, outcome, reason, spent_cpu_s, budget_cpu_s]
      properties:
        round:
          type: integer
          minimum: 0
          description: The latest round written (0 is the grid).
        state:
          $ref: '#/components/schemas/RefinementState'
        outcome:
          $ref: '#/components/schemas/RefinementOutcome'
        reason:
          type: string
          description: 'The latest round''s reason: "the initial grid: 30 jobs", "round 2: 4 decisions, 12 jobs (~1.25 CPU s)", "goal met: ...", "budget: ...".'
        spent_cpu_s:
          type: number
          minimum: 0
          description: CPU seconds of the results the sweep's own jobs computed (wall seconds where a result has no CPU time); a reused result costs nothing.
        budget_cpu_s:
          type: number
          nullable: true
          description: The goal's `budget_cpu_s`; null when it has none.
      example:
        round: 2
        state: refining
        outcome: batch
        reason: 'round 2: 4 decisions, 12 jobs (~1.25 CPU s)'
        spent_cpu_s: 3.61
        budget_cpu_s: null

    RefinementDecision:
      type: object
      description: |
        One decision of a round: `grid` (round 0: the initial grid; no pressure, mu or gamma),
        `gamma` (a point inserted at `gamma` on the curve (pressure, mu), running the grid's
        seeds) or `seeds` (seeds added at the point). `jobs` counts its jobs, the unsheared
        controls (gamma 0) of new seeds included where the curve has controls.
      required: [kind, pressure, mu, gamma, seeds, jobs, reason]
      properties:
        kind:
          type: string
          enum: [grid, gamma, seeds]
        pressure: {type: number, nullable: true}
        mu: {type: number, nullable: true}
        gamma: {type: number, nullable: true}
        seeds:
          type: array
          description: 'The seeds it runs at the point (`grid`: the grid''s seeds).'
          items: {type: integer, format: int64}
        jobs: {type: integer, minimum: 0}
        reason:
          type: string
          description: 'What and why: "γ = 0.00316 inserted at P̂ = 0.0002, μ = 1: δφ changes sign beyond 2σ (the onset of dilatancy, γ_c) between γ = 0.001 (+0.0012 ± 0.00016) and γ = 0.01 (-0.004 ± 0.00067), a factor 10 > 1.26".'

    RefinementRound:
      type: object
      description: |
        One round, written once with its decisions and jobs (a round is planned once, whatever
        restarts or concurrent reports happen). The last round of a stopped refinement adds no
        jobs and carries the stop in `outcome` and `reason`.
      required: [round, planned_at, jobs, estimated_cpu_s, spent_cpu_s, outcome, reason, decisions]
      properties:
        round: {type: integer, minimum: 0}
        planned_at: {type: number, description: Unix seconds.}
        jobs: {type: integer, minimum: 0, description: Jobs the round added (as written).}
        estimated_cpu_s: {type: number, minimum: 0, description: 'The estimated CPU seconds of its jobs (round 0: the grid''s estimate).'}
        spent_cpu_s: {type: number, minimum: 0, description: What the sweep had spent when the round was planned.}
        outcome: {$ref: '#/components/schemas/RefinementOutcome'}
        reason: {type: string}
        decisions:
          type: array
          items: {$ref: '#/components/schemas/RefinementDecision'}

    RefinementCurve:
      type: object
      description: |
        Where one curve (pressure, mu) stands, from the sweep's jobs as they are now
        (statistics over seeds: a point with fewer than 2 seeds that gave a δφ decides
        nothing). Null where there is no value yet; each note says why, or where it stands.
      required: [pressure, mu, points, gamma_c, gamma_c_bracket, gamma_c_resolved, gamma_c_note,
                 peak_gamma, peak_bracket, delta_phi_max, delta_phi_max_se, peak_resolved, peak_note]
      properties:
        pressure: {type: number}
        mu: {type: number}
        points: {type: integer, minimum: 0, description: Points with gamma above 0 whose δφ came from at least 2 seeds.}
        gamma_c:
          type: number
          nullable: true
          description: The geometric mean of `gamma_c_bracket` (not the claims checker's γ_c, which is the bracket's upper end).
        gamma_c_bracket:
          type: array
          nullable: true
          minItems: 2
          maxItems: 2
          items: {type: number}
          description: '[lo, hi]: hi the smallest gamma from which on δφ is significantly negative (mean + z se < 0) at every larger gamma, lo the point below it; null when there is none (no onset on the grid, or at its smallest gamma).'
        gamma_c_resolved: {type: boolean, description: 'hi / lo within `gamma_resolution` (false without one).'}
        gamma_c_note: {type: string}
        peak_gamma: {type: number, nullable: true, description: The gamma of the largest mean δφ when it is significantly positive.}
        peak_bracket:
          type: array
          nullable: true
          minItems: 2
          maxItems: 2
          items: {type: number}
          description: '[lo, hi]: the peak''s neighbours (the peak itself at an edge of the grid).'
        delta_phi_max: {type: number, nullable: true}
        delta_phi_max_se: {type: number, nullable: true, description: Its between-seed standard error.}
        peak_resolved: {type: boolean, description: 'Both gaps to its neighbours within `gamma_resolution` (false without one).'}
        peak_note: {type: string}

    Refinement:
      type: object
      description: |
        `GET /api/sweeps/{id}/refinement`: the `RefinementStatus` keys, the sweep's id and
        goal, every round and every curve.
      required: [sweep_id, goal, round, state, outcome, reason, spent_cpu_s, budget_cpu_s, rounds, curves]
      properties:
        sweep_id: {type: integer, format: int64}
        goal:
          description: 'The goal with every key: the defaults filled in (`max_seeds`, `z`, `max_rounds` are never null), null where `delta_phi_error`, `gamma_resolution` or `budget_cpu_s` is unset.'
          required: [delta_phi_error, gamma_resolution, budget_cpu_s, max_seeds, z, max_rounds]
          allOf:
            - $ref: '#/components/schemas/Goal'
        round: {type: integer, minimum: 0}
        state: {$ref: '#/components/schemas/RefinementState'}
        outcome: {$ref: '#/components/schemas/RefinementOutcome'}
        reason: {type: string}
        spent_cpu_s: {type: number, minimum: 0}
        budget_cpu_s: {type: number, nullable: true}
        rounds:
          type: array
          description: Every round, oldest (0, the grid) first.
          items: {$ref: '#/components/schemas/RefinementRound'}
        curves:
          type: array
          description: One per curve, in (pressure, mu) order.
          items: {$ref: '#/components/schemas/RefinementCurve'}

    CampaignReport:
      type: object
      description: |
        GET /api/campaigns/{id}/report: the paper's claims checked on the campaign's stored
        results (server/claims.hpp; docs/reproducing.md, "The claims, as code"), with the data
        of the paper's figures, the fidelity, the cost and the phi_ini dependence
        (server/phi_ini_dependence.hpp). Measured numbers are null where undefined (fewer than
        two seeds for an error, no shear for a modulus).
      required: [campaign, fidelity, cost, snapshot_job_id, engine, z, min_seeds, method, points, delta_phi_max,
                 critical_strains, claims, phi0_reading, phi_ini_dependence]
      properties:
        campaign:
          type: object
          required: [id, name, state, created_at, counts, total, reused, progress, definition]
          properties:
            id: {type: integer, format: int64}
            name: {type: string}
            state: {type: string}
            created_at: {type: number}
            counts: {type: object, additionalProperties: {type: integer}}
            total: {type: integer}
            reused: {type: integer}
            progress: {type: number}
            eta_s: {type: number, nullable: true}
            definition:
              type: object
              required: [kind, preset, params, seeds, parts, fidelity]
              properties:
                kind: {type: string, enum: [paper]}
                preset: {type: string}
                params: {type: object}
                seeds: {}
                parts:
                  type: array
                  items:
                    type: object
                    required: [figure, pressure, mu, gamma]
                    properties:
                      figure: {type: string}
                      pressure: {type: array, items: {type: number}}
                      mu: {type: array, items: {type: number}}
                      gamma: {type: array, items: {type: number}}
                fidelity: {type: object, description: 'every engine parameter but pressure, gamma, mu and seed'}
        fidelity:
          type: object
          description: 'the settings every job shares; null where the definition lacks one (an older campaign)'
          required: [preset, seeds, n, frequency, dt, transient_cycles, measured_cycles, phi_ini]
          additionalProperties: {nullable: true}
        cost:
          type: object
          required: [results, cpu_s, wall_s]
          properties:
            results: {type: integer}
            cpu_s: {type: number}
            wall_s: {type: number}
        snapshot_job_id: {type: integer, format: int64, nullable: true}
        engine:
          type: object
          required: [version, git_commit, build_type]
          properties:
            version: {type: string}
            git_commit: {type: string}
            build_type: {type: string}
        z: {type: number}
        min_seeds: {type: integer}
        method: {type: string}
        points:
          type: array
          items:
            $ref: '#/components/schemas/ReportPoint'
        delta_phi_max:
          type: array
          items:
            type: object
            required: [pressure, mu, gamma, delta_phi, delta_phi_se, seeds, complete, job_ids]
            properties:
              pressure: {type: number}
              mu: {type: number}
              gamma: {type: number, nullable: true}
              delta_phi: {type: number, nullable: true}
              delta_phi_se: {type: number, nullable: true}
              seeds: {type: integer}
              complete: {type: boolean}
              job_ids: {type: array, items: {type: integer}}
        critical_strains:
          type: array
          items:
            type: object
            required: [pressure, mu, gamma_c, gamma_c_bracket, gamma_c_note, gamma_s, gamma_s_bracket, gamma_s_note,
                       storage_modulus_plateau, gamma_y, gamma_y_bracket, gamma_y_note, stroboscopic_floor]
            properties:
              pressure: {type: number}
              mu: {type: number}
              gamma_c: {type: number, nullable: true}
              gamma_c_bracket: {type: array, items: {type: number}, nullable: true}
              gamma_c_note: {type: string, nullable: true}
              gamma_s: {type: number, nullable: true}
              gamma_s_bracket: {type: array, items: {type: number}, nullable: true}
              gamma_s_note: {type: string, nullable: true}
              storage_modulus_plateau: {type: number, nullable: true}
              gamma_y: {type: number, nullable: true, description: 'the yielding strain: where the stroboscopic displacement first exceeds 10 times its floor (claim 10)'}
              gamma_y_bracket: {type: array, items: {type: number}, nullable: true}
              gamma_y_note: {type: string, nullable: true}
              stroboscopic_floor: {type: number, nullable: true, description: 'the mean square displacement at the curve''s smallest gamma, d0^2'}
        claims:
          type: array
          items:
            type: object
            required: [id, statement, verdict, test, reason, checks, evidence]
            properties:
              id: {type: integer, minimum: 1}
              statement: {type: string}
              verdict: {type: string, enum: [holds, fails, not enough data]}
              test: {type: string}
              reason: {type: string}
              checks:
                type: array
                items:
                  type: object
                  required: [verdict, text]
                  properties:
                    verdict: {type: string, enum: [holds, fails, not enough data]}
                    text: {type: string}
              evidence: {type: array, items: {type: object}}
        phi0_reading:
          type: object
          required: [phi0, controls, results_without_control]
          properties:
            phi0: {type: string, enum: [relaxed, unsheared]}
            controls: {type: array, items: {$ref: '#/components/schemas/ReportPoint'}}
            results_without_control: {type: integer}
        phi_ini_dependence:
          type: object
          required: [campaigns, curves]
          properties:
            campaigns:
              type: array
              items:
                type: object
                required: [id, phi_ini]
                properties:
                  id: {type: integer, format: int64}
                  phi_ini: {type: number}
            curves:
              type: array
              items:
                type: object
                required: [pressure, mu, points]
                properties:
                  pressure: {type: number}
                  mu: {type: number}
                  points:
                    type: array
                    items:
                      type: object
                      required: [phi_ini, campaign_id, delta_phi_max, delta_phi_max_se, gamma, seeds, complete, phi0,
                                 phi0_se, phi0_seeds]
                      properties:
                        phi_ini: {type: number}
                        campaign_id: {type: integer, format: int64}
                        delta_phi_max: {type: number, nullable: true}
                        delta_phi_max_se: {type: number, nullable: true}
                        gamma: {type: number, nullable: true}
                        seeds: {type: integer}
                        complete: {type: boolean}
                        phi0: {type: number, nullable: true}
                        phi0_se: {type: number, nullable: true}
                        phi0_seeds: {type: integer}

    ReportPoint:
      type: object
      description: 'one (P, mu, gamma) of a campaign report, grouped over seeds (9 significant digits)'
      required: [pressure, mu, gamma, seeds, delta_phi, delta_phi_se, delta_phi_sd, delta_phi_err, storage_modulus,
                 storage_modulus_se, storage_modulus_seeds, phi0, stroboscopic_msd, stroboscopic_msd_se,
                 stroboscopic_msd_seeds, irreversible_fraction, job_ids]
      properties:
        pressure: {type: number}
        mu: {type: number}
        gamma: {type: number}
        seeds: {type: integer}
        delta_phi: {type: number, nullable: true}
        delta_phi_se: {type: number, nullable: true}
        delta_phi_sd: {type: number, nullable: true}
        delta_phi_err: {type: number, nullable: true}
        storage_modulus: {type: number, nullable: true}
        storage_modulus_se: {type: number, nullable: true}
        storage_modulus_seeds: {type: integer}
        phi0: {type: number, nullable: true}
        stroboscopic_msd: {type: number, nullable: true}
        stroboscopic_msd_se: {type: number, nullable: true}
        stroboscopic_msd_seeds: {type: integer}
        irreversible_fraction: {type: number, nullable: true}
        job_ids: {type: array, items: {type: integer}}

    SweepCreated:
      type: object
      required: [id, jobs, reused, url, estimated_cpu_s, estimate_measured]
      properties:
        id:
          type: integer
          format: int64
        jobs:
          type: integer
          minimum: 1
          maximum: 100000
          description: Jobs created (duplicates dropped).
        reused:
          type: integer
          minimum: 0
          description: Of these, jobs created `done` with an already stored result.
        url:
          type: string
          description: '`/api/sweeps/{id}`'
        estimated_cpu_s:
          type: number
          minimum: 0
          description: 'The sum over the jobs of dilatancy::estimate_cost: CPU seconds on one core (a preset''s measured cost where a job keeps every parameter but pressure, gamma, mu and seed of it, with μ > 0; else the cost model).'
        estimate_measured:
          type: boolean
          description: Whether every job's estimate was a preset's measured cost.
      example:
        id: 3
        jobs: 8
        reused: 2
        url: /api/sweeps/3
        estimated_cpu_s: 5.9
        estimate_measured: true

    JobState:
      type: string
      enum: [queued, running, done, failed, cancelled]

    SweepState:
      type: string
      enum: [queued, running, done, failed, cancelled]
      description: |
        With no job queued or running: `failed` if any failed, else `cancelled` if any was
        cancelled, else `done`. Otherwise `running` if any job is running or any job is done,
        failed or cancelled; else `queued`. A sweep with a goal whose refinement is `refining`
        is `running` whenever it is not `queued`, also between rounds (none of its jobs left,
        the next round not yet planned).

    Counts:
      type: object
      description: Jobs of the sweep in each state (every state present, 0 included).
      required: [queued, running, done, failed, cancelled]
      properties:
        queued:
          type: integer
          minimum: 0
        running:
          type: integer
          minimum: 0
        done:
          type: integer
          minimum: 0
        failed:
          type: integer
          minimum: 0
        cancelled:
          type: integer
          minimum: 0

    Sweep:
      type: object
      description: A sweep summary.
      required: [id, name, description, tags, priority, created_at, spec, counts, total, reused, progress, eta_s,
                 eta_basis, estimated_job_s, state]
      properties:
        id:
          type: integer
          format: int64
        name:
          type: string
        description:
          type: string
        tags:
          type: array
          items: {type: string}
        priority:
          type: integer
          minimum: -1000000
          maximum: 1000000
        created_at:
          type: number
          description: Unix seconds.
        spec:
          description: |
            The submitted body, stored as given (after it passed the checks of `SweepRequest`;
            numbers keep their JSON form, so a priority sent as `5.0` reads back as `5.0`). A
            campaign's is `{"name", "campaign": definition}` (`POST /api/campaigns`: the
            definition with the resolved `parts`, `seeds` and `fidelity`), with its `goal` as
            given.
          anyOf:
            - $ref: '#/components/schemas/SweepRequest'
            - type: object
              additionalProperties: false
              required: [name, campaign]
              properties:
                name: {type: string}
                campaign: {type: object}
                goal: {$ref: '#/components/schemas/Goal'}
        counts:
          $ref: '#/components/schemas/Counts'
        total:
          type: integer
          minimum: 0
          description: Jobs of the sweep.
        reused:
          type: integer
          minimum: 0
          description: Jobs currently marked reused (done with a result computed by another job).
        progress:
          type: number
          minimum: 0
          maximum: 1
          description: |
            (done + failed + cancelled + the sum of running jobs' progress fractions, each
            clamped to [0, 1]) / total; 1 for a sweep without jobs.
        eta_s:
          type: number
          nullable: true
          minimum: 0
          description: |
            Seconds left: the work left (queued jobs plus what running jobs have left) times
            the time per job (`eta_basis`), spread over the workers seen within one lease (at
            least one). The time per job: the mean wall time of this sweep's last 50 computed
            results once it has 3 of them; before that the sweep's estimated seconds per job
            from submission (`estimated_job_s`: a preset's measured cost, or the cost model);
            for sweeps without an estimate its own results, the last 50 results of any sweep, or
            the running jobs' progress extrapolated. 0 when nothing is left; null when unknown.
        eta_basis:
          type: string
          nullable: true
          enum: [own jobs, preset cost, cost model, recent results, running jobs, null]
          description: What `eta_s` is based on; null when nothing is left or it is unknown.
        estimated_job_s:
          type: number
          nullable: true
          description: The mean estimated CPU seconds per job at submission (null for sweeps stored before).
        state:
          $ref: '#/components/schemas/SweepState'
        refinement:
          description: Only for a sweep (or campaign) with a `goal`; absent otherwise.
          allOf:
            - $ref: '#/components/schemas/RefinementStatus'

    SweepList:
      type: object
      required: [sweeps]
      properties:
        sweeps:
          type: array
          items:
            $ref: '#/components/schemas/Sweep'

    CancelResult:
      type: object
      required: [cancelled]
      properties:
        cancelled:
          type: integer
          minimum: 0
          description: Jobs that went from queued or running to cancelled.
      example:
        cancelled: 5

    RetryResult:
      type: object
      required: [requeued]
      properties:
        requeued:
          type: integer
          minimum: 1
          description: Failed jobs that went back to the queue.
      example:
        requeued: 2

    Progress:
      type: object
      nullable: true
      description: |
        A job's latest progress, as its worker last reported it in a heartbeat; null before
        the first heartbeat of an attempt (kept after the job is done, failed or cancelled).
        Only these keys are kept (each only when the heartbeat had it, not null; `{}` after a
        heartbeat without progress); every number is finite.
      properties:
        phase:
          type: string
          maxLength: 40
          description: '`growth`, `relaxation` or `shear`'
        cycle:
          type: number
          description: Shear cycles done (fractional).
        cycles_total:
          type: number
          description: Transient + measured cycles.
        fraction:
          type: number
          description: Of the whole run, by steps (0..1).
        phi:
          type: number
          description: The current area fraction.
        phi_cycles:
          type: array
          maxItems: 200000
          items:
            type: number
          description: |
            phi at the end of each shear cycle so far, transient and measured cycles in order
            (so a page can draw phi per cycle as it grows); at most 200000 finite numbers.
      example:
        phase: shear
        cycle: 1.5
        cycles_total: 5
        fraction: 0.4
        phi: 0.8301
        phi_cycles: [0.83412, 0.83398]

    Provenance:
      type: object
      nullable: true
      description: |
        Where and how the job's stored result was computed (for a reused job, by another
        job); null unless the job is done.
      required: [engine_version, git_commit, build_type, seed, host, worker_id, started_at,
                 finished_at, wall_time_s, computed_by_job, cpu_time_s]
      properties:
        engine_version:
          type: string
        git_commit:
          type: string
        build_type:
          type: string
        seed:
          type: integer
          format: int64
        host:
          type: string
        worker_id:
          type: string
        started_at:
          type: number
          description: Unix seconds, as the worker reported it.
        finished_at:
          type: number
          description: Unix seconds, as the worker reported it.
        wall_time_s:
          type: number
          minimum: 0
        computed_by_job:
          type: integer
          format: int64
          description: The job whose worker computed the result.
        slurm_job:
          type: string
          nullable: true
          description: The Slurm job of the pilot that computed the result (`12345_7`); null outside Slurm.
        cpu_time_s:
          type: number
          nullable: true
          minimum: 0
          description: CPU seconds of the engine's thread (CLOCK_THREAD_CPUTIME_ID), the cost figure on a shared machine; null for results from before it was recorded.

    JobSummary:
      type: object
      description: A job as `/api/sweeps/{id}/jobs` lists it (no `result`, no `provenance`).
      required: [id, sweep_id, state, params, identity, pressure, gamma, mu, seed, attempts,
                 max_attempts, worker_id, progress, error, reused, created_at, started_at,
                 finished_at, host, slurm_job, estimated_s]
      properties:
        id:
          type: integer
          format: int64
        sweep_id:
          type: integer
          format: int64
        state:
          $ref: '#/components/schemas/JobState'
        params:
          $ref: '#/components/schemas/EngineParams'
        identity:
          type: string
          description: '`engine VERSION CANONICAL_PARAMS_JSON`; equal identities share one result.'
        pressure:
          type: number
        gamma:
          type: number
        mu:
          type: number
        seed:
          type: integer
          format: int64
        attempts:
          type: integer
          minimum: 0
          description: Claims of the current round (reset by retry; not counted by release).
        max_attempts:
          type: integer
          minimum: 1
        worker_id:
          type: string
          nullable: true
          description: The worker that holds or last held the job; null when queued.
        progress:
          $ref: '#/components/schemas/Progress'
        error:
          type: string
          nullable: true
          description: The last failure's message (or lease expiry); null once the job is done.
        reused:
          type: boolean
          description: Done with a result computed by another job.
        created_at:
          type: number
          description: Unix seconds.
        started_at:
          type: number
          nullable: true
          description: Unix seconds of the current attempt's claim.
        finished_at:
          type: number
          nullable: true
          description: Unix seconds the job became done, failed or cancelled.
        host:
          type: string
          nullable: true
          description: The host of the latest claim (`offline` while leased to an export); null before any.
        slurm_job:
          type: string
          nullable: true
          description: The Slurm job of the pilot that made the latest claim (`12345_7`); null outside Slurm.
        estimated_s:
          type: number
          nullable: true
          description: Estimated seconds on one core of the reference machine (the cost model).

    Job:
      description: A job with its result and provenance (both null unless the job is done).
      allOf:
        - $ref: '#/components/schemas/JobSummary'
        - type: object
          required: [result, provenance]
          properties:
            result:
              type: object
              nullable: true
              additionalProperties: true
              description: |
                The engine's full result JSON as the worker delivered it (the shape of
                `EngineResult`); null unless the job is done.
            provenance:
              $ref: '#/components/schemas/Provenance'
            checkpoint:
              allOf:
                - $ref: '#/components/schemas/CheckpointInfo'
              nullable: true
              description: The latest checkpoint while the job is queued or running; else null.

    JobsPage:
      type: object
      required: [jobs, total, limit, offset]
      properties:
        jobs:
          type: array
          items:
            $ref: '#/components/schemas/JobSummary'
        total:
          type: integer
          minimum: 0
          description: Jobs matching the filter in all.
        limit:
          type: integer
          minimum: 1
          maximum: 10000
        offset:
          type: integer
          minimum: 0

    ResultRow:
      type: object
      required: [job_id, sweep_id, pressure, gamma, mu, seed, delta_phi, delta_phi_err, phi0,
                 storage_modulus, loss_modulus, stroboscopic_msd, irreversible_fraction,
                 engine_version, finished_at]
      description: |
        One result: the point, then every measured field of `GET /api/result-fields` in its
        order (api.live checks the two agree); the engine's outputs are null where it reported a
        non-finite value, or, for a field its engine did not have, none.
      properties:
        job_id:
          type: integer
          format: int64
        sweep_id:
          type: integer
          format: int64
        pressure:
          type: number
        gamma:
          type: number
        mu:
          type: number
        seed:
          type: integer
          format: int64
        delta_phi:
          type: number
          nullable: true
        delta_phi_err:
          type: number
          nullable: true
        phi0:
          type: number
          nullable: true
        storage_modulus:
          type: number
          nullable: true
        loss_modulus:
          type: number
          nullable: true
        stroboscopic_msd:
          type: number
          nullable: true
          description: 'd0^2; null for a result of an engine before issue 31 (GET /api/result-fields)'
        irreversible_fraction:
          type: number
          nullable: true
        engine_version:
          type: string
        finished_at:
          type: number
          description: Unix seconds the computation finished (as the worker reported it).

    ResultsPage:
      type: object
      required: [results, total, limit, offset, next_offset]
      properties:
        results:
          type: array
          items:
            $ref: '#/components/schemas/ResultRow'
        total:
          type: integer
          format: int64
          minimum: 0
          description: Rows matching the filters in all.
        limit:
          type: integer
          minimum: 1
          maximum: 10000
        offset:
          type: integer
          minimum: 0
        next_offset:
          type: integer
          format: int64
          nullable: true
          description: The offset of the next page; null on the last page.

    AggregateGroup:
      type: object
      description: |
        The results of one parameter set over its seeds: every engine parameter but the seed
        (`params`) and the engine version agree. The engine's outputs are means over the
        group's non-null values, null where there are none.
      required: [pressure, mu, gamma, n, delta_phi, delta_phi_err, delta_phi_sem, phi0,
                 storage_modulus, loss_modulus, stroboscopic_msd, irreversible_fraction, params,
                 engine_version, seeds]
      properties:
        pressure:
          type: number
          description: One member's stored pressure (the members agree to 9 significant digits).
        mu:
          type: number
          description: One member's stored mu.
        gamma:
          type: number
          description: One member's stored gamma.
        n:
          type: integer
          minimum: 0
          description: |
            The group's results with a non-null `delta_phi` (its seeds); 0 when every member's
            `delta_phi` is null.
        delta_phi:
          type: number
          nullable: true
          description: The mean `delta_phi` over the n results.
        delta_phi_err:
          type: number
          nullable: true
          description: |
            n > 1: the standard error between seeds (= `delta_phi_sem`); otherwise the mean of
            the group's non-null `delta_phi_err` (n = 1: the run's own error).
        delta_phi_sem:
          type: number
          nullable: true
          minimum: 0
          description: |
            n > 1: the standard error of the mean between seeds,
            `sqrt(sum (x - mean)^2 / (n - 1) / n)`; otherwise null.
        phi0:
          type: number
          nullable: true
          description: The mean `phi0`.
        storage_modulus:
          type: number
          nullable: true
          description: The mean storage modulus.
        loss_modulus:
          type: number
          nullable: true
          description: The mean loss modulus.
        stroboscopic_msd:
          type: number
          nullable: true
          description: The mean stroboscopic displacement (d0^2), over the members that have it.
        irreversible_fraction:
          type: number
          nullable: true
          description: The mean fraction of disks that did not come back.
        params:
          type: object
          additionalProperties:
            type: number
          description: |
            The group's engine parameters: its first member's canonical `params` (as the job
            carries them) less `seed`. A job stored before a parameter existed lacks that key.
        engine_version:
          type: string
          description: The engine version of the group's results.
        seeds:
          type: array
          items:
            type: integer
            format: int64
          description: The seeds of the group's results (every member, n counts those with a finite delta_phi), ascending.

    AggregatePage:
      type: object
      required: [groups, total, grouped_by]
      properties:
        groups:
          type: array
          items:
            $ref: '#/components/schemas/AggregateGroup'
          description: Every group, in the order of the `grouped_by` keys (pressure, mu, gamma first).
        total:
          type: integer
          minimum: 0
          description: The number of groups.
        grouped_by:
          type: array
          items:
            type: string
          description: |
            What the members of a group share: every engine parameter but the seed (pressure,
            mu and gamma first, then the others in the engine's order), and `engine_version`.
      example:
        groups:
          - pressure: 0.002
            mu: 0.5
            gamma: 0.0001
            n: 3
            delta_phi: -0.00012
            delta_phi_err: 0.00003
            delta_phi_sem: 0.00003
            phi0: 0.8341
            storage_modulus: 0.0123
            loss_modulus: 0.0012
            stroboscopic_msd: 1.4e-06
            irreversible_fraction: 0.006
            params: {n: 500, pressure: 0.002, gamma: 0.0001, frequency: 0.0001, mu: 0.5, dt: 0.05,
                     transient_cycles: 10, measured_cycles: 10, phi_ini: 0.82, skin: 0.15,
                     samples_per_cycle: 100, growth_steps: 20000, relax_max_steps: 2000000,
                     max_overlap: 0.25, growth_friction: 0, relax_friction: 1, relax_min_steps: 0,
                     phi_ini_region: 0, damping_velocity: 0, slip_rule: 0,
                     pressure_ramp_steps: 0, wall_damping: 1, normal_law: 0,
                     youngs_modulus: 50, poisson_ratio: 0.3, hertz_damping: 110, hertz_x_gamma: 1}
            engine_version: 0.1.0
            seeds: [1, 2, 3]
          - pressure: 0.002
            mu: 0.5
            gamma: 0.1
            n: 1
            delta_phi: -0.0041
            delta_phi_err: 0.0004
            delta_phi_sem: null
            phi0: 0.8339
            storage_modulus: 0.0051
            loss_modulus: 0.0019
            stroboscopic_msd: 0.012
            irreversible_fraction: 0.41
            params: {n: 500, pressure: 0.002, gamma: 0.1, frequency: 0.0001, mu: 0.5, dt: 0.05,
                     transient_cycles: 10, measured_cycles: 10, phi_ini: 0.82, skin: 0.15,
                     samples_per_cycle: 100, growth_steps: 20000, relax_max_steps: 2000000,
                     max_overlap: 0.25, growth_friction: 0, relax_friction: 1, relax_min_steps: 0,
                     phi_ini_region: 0, damping_velocity: 0, slip_rule: 0,
                     pressure_ramp_steps: 0, wall_damping: 1, normal_law: 0,
                     youngs_modulus: 50, poisson_ratio: 0.3, hertz_damping: 110, hertz_x_gamma: 1}
            engine_version: 0.1.0
            seeds: [1]
        grouped_by: [pressure, mu, gamma, n, frequency, dt, transient_cycles, measured_cycles,
                     phi_ini, skin, samples_per_cycle, growth_steps, relax_max_steps, max_overlap,
                     growth_friction, relax_friction, relax_min_steps, phi_ini_region, damping_velocity,
                     slip_rule, pressure_ramp_steps, wall_damping, normal_law, youngs_modulus,
                     poisson_ratio, hertz_damping, hertz_x_gamma, engine_version]
        total: 2

    Snapshot:
      type: object
      description: |
        A frame of a state, as the engine's `dump_json` writes it (`dilatancy-run --dump`;
        `engine/json/engine_json.hpp`, `engine/include/dilatancy/dump.hpp`): every number as the
        engine had it (the shortest text that reads back as the same double), non-finite
        numbers written as null. `walls` only with walls. Each group of disks is columns of
        equal length. `id`: the disk's identity, 1 + its index when the run started (the
        LAMMPS atom id, stable over a trajectory). In a contact, `i` and `j` index the engine's
        particle arrays: `j < n_bulk` is a bulk disk (the index into `particles`); with `wall:
        true`, `j >= n_bulk` is a wall disk, and `row` (`bottom` or `top`) and `k` (its index in
        that row) say which. `normal`: f_n along n_ij (positive: repulsive); `tangential`: f_t
        along ẑ × n_ij, on i. Forces are those the next step would apply. Snapshots stored
        before this version have `box`, `particles` (x, y, diameter), `walls` (x, y per row)
        and `contacts` only, rounded to 7 significant digits. The server serves what the worker
        delivered, unchanged. Units: d0 = m0 = kn = 1.
      required: [box, particles, contacts]
      additionalProperties: true
      properties:
        step:
          type: integer
          description: The engine's step count at the frame.
        time:
          type: number
          nullable: true
          description: The engine's time at the frame (sqrt(m0/kn) units).
        box:
          type: object
          required: [lx, ly, periodic_y]
          properties:
            lx:
              type: number
              nullable: true
              description: The box's width (periodic in x).
            ly:
              type: number
              nullable: true
              description: The box's height; with walls, the walls' current separation.
            periodic_y:
              type: boolean
        particles:
          allOf:
            - $ref: '#/components/schemas/SnapshotDisks'
          description: 'The bulk disks, x in [0, lx); with `diameter`.'
        walls:
          type: object
          description: The two rows of wall disks (only with walls), each disk of `diameter`.
          required: [diameter, y_bottom, y_top, bottom, top]
          properties:
            diameter:
              type: number
              nullable: true
            y_bottom:
              type: number
              nullable: true
            y_top:
              type: number
              nullable: true
            bottom:
              $ref: '#/components/schemas/SnapshotDisks'
            top:
              $ref: '#/components/schemas/SnapshotDisks'
        contacts:
          type: array
          items:
            $ref: '#/components/schemas/SnapshotContact'
      example:
        step: 2000
        time: 100
        box: {lx: 40, ly: 38.2, periodic_y: false}
        particles:
          id: [7, 2]
          x: [1.25, 3.5]
          y: [2.75, 2.9]
          vx: [0.001, -0.0005]
          vy: [0, 0.0002]
          omega: [0.01, -0.003]
          diameter: [1, 0.7]
          fx: [0.0021, -0.0004]
          fy: [-0.001, 0.0011]
          torque: [0.00015, -0.00003]
        walls:
          diameter: 1
          y_bottom: 0
          y_top: 38.2
          bottom: {id: [3, 4], x: [0.5, 1.5], y: [0, 0], vx: [0, 0], vy: [0, 0], omega: [0, 0], fx: [0, 0], fy: [0.002, 0], torque: [0, 0]}
          top: {id: [5, 6], x: [0.5, 1.5], y: [38.2, 38.2], vx: [0, 0], vy: [0, 0], omega: [0, 0], fx: [0, 0], fy: [-0.002, 0], torque: [0, 0]}
        contacts:
          - {i: 0, j: 1, normal: 0.0021, tangential: -0.0003, sliding: false, wall: false}
          - {i: 0, j: 2, normal: 0.0017, tangential: 0.0001, sliding: true, wall: true,
             row: bottom, k: 0}

    SnapshotDisks:
      type: object
      description: >-
        A group of disks as columns: `id`; `x`, `y`; `vx`, `vy` (the velocity at the time of
        the positions); `omega` (the spin, 0 for wall disks); `fx`, `fy` (the sum of the disk's
        contact forces, no body force); `torque` (−(d/2) Σ f_t). The bulk's also `diameter`.
      required: [x, y]
      properties:
        id:
          type: array
          items:
            type: integer
            minimum: 1
        x:
          type: array
          items:
            type: number
            nullable: true
        y:
          type: array
          items:
            type: number
            nullable: true
        vx:
          type: array
          items:
            type: number
            nullable: true
        vy:
          type: array
          items:
            type: number
            nullable: true
        omega:
          type: array
          items:
            type: number
            nullable: true
        diameter:
          type: array
          items:
            type: number
            nullable: true
        fx:
          type: array
          items:
            type: number
            nullable: true
        fy:
          type: array
          items:
            type: number
            nullable: true
        torque:
          type: array
          items:
            type: number
            nullable: true

    SnapshotContact:
      type: object
      required: [i, j, normal, tangential, sliding, wall]
      properties:
        i:
          type: integer
          minimum: 0
        j:
          type: integer
          minimum: 0
        normal:
          type: number
          nullable: true
          description: The normal force.
        tangential:
          type: number
          nullable: true
          description: The tangential force.
        sliding:
          type: boolean
        wall:
          type: boolean
          description: '`j` is a wall disk.'
        row:
          type: string
          enum: [bottom, top]
          description: 'Only with `wall: true`.'
        k:
          type: integer
          minimum: 0
          description: "Only with `wall: true`: the wall disk's index in its row."

    Preset:
      type: object
      required: [name, description, params, seconds_per_job, measured_error, error_basis]
      properties:
        name:
          type: string
        description:
          type: string
        params:
          $ref: '#/components/schemas/EngineParams'
        seconds_per_job:
          type: number
          nullable: true
          description: Measured CPU seconds of one job on one core of the development machine (the accuracy–cost study, scripts/study.sh); null when not measured.
        measured_error:
          type: number
          nullable: true
          description: The measured error of δφ (see error_basis); null when not measured.
        error_basis:
          type: string
          description: What measured_error is, in words.
      example:
        name: draft
        description: '0.7 CPU seconds per job, for demos and tests only: N = 400, fast cycles (Omega/2pi = 2e-3), 2 + 3 cycles; measured error of dphi up to 0.025 (the wrong sign at gamma0,eff = 0.1)'
        params:
          n: 400
          pressure: 0.002
          gamma: 0.01
          frequency: 0.002
          mu: 1
          dt: 0.05
          transient_cycles: 2
          measured_cycles: 3
          phi_ini: 0.82
          seed: 1
          skin: 0.15
          samples_per_cycle: 20
          growth_steps: 5000
          relax_max_steps: 2000000
        seconds_per_job: 0.74
        measured_error: 0.025
        error_basis: 'largest |dphi - dphi(paper)| over the study''s 4 reference points (significant at all 4)'

    ResultFieldList:
      type: object
      required: [fields]
      properties:
        fields:
          type: array
          items:
            type: object
            required: [name, unit, meaning, required]
            additionalProperties: false
            properties:
              name: {type: string, description: 'the key in a result row, the CSV column, the engine result''s key'}
              unit: {type: string, description: 'in d0 = m0 = kn = 1; empty for a pure number'}
              meaning: {type: string}
              required: {type: boolean, description: 'every result has it; otherwise an older engine''s is null'}
      example:
        fields:
          - {name: delta_phi, unit: '', meaning: 'density change ...', required: true}
          - {name: stroboscopic_msd, unit: 'd0^2', meaning: 'the bulk disks'' mean square non-affine displacement ...', required: false}

    PresetList:
      type: object
      required: [presets]
      properties:
        presets:
          type: array
          minItems: 3
          items:
            $ref: '#/components/schemas/Preset'

    JobEvent:
      type: object
      description: The data of a `job` event.
      required: [id, sweep_id, state, progress]
      properties:
        id:
          type: integer
          format: int64
        sweep_id:
          type: integer
          format: int64
        state:
          $ref: '#/components/schemas/JobState'
        progress:
          $ref: '#/components/schemas/Progress'

    SweepEvent:
      type: object
      description: The data of a `sweep` event.
      required: [id, state, counts, progress, eta_s]
      properties:
        id:
          type: integer
          format: int64
        state:
          $ref: '#/components/schemas/SweepState'
        counts:
          $ref: '#/components/schemas/Counts'
        progress:
          type: number
          minimum: 0
          maximum: 1
        eta_s:
          type: number
          nullable: true
          minimum: 0
        refinement:
          type: object
          description: Only for a sweep with a `goal`; absent otherwise. The summary's `refinement` less its reason and CPU seconds.
          required: [round, state, outcome]
          properties:
            round:
              type: integer
              minimum: 0
            state:
              $ref: '#/components/schemas/RefinementState'
            outcome:
              $ref: '#/components/schemas/RefinementOutcome'

    WorkerId:
      type: string
      minLength: 1
      maxLength: 200
      description: The worker's name, 1 to 200 characters (UTF-8 bytes).
      example: host-123

    Attempt:
      type: integer
      minimum: 1
      maximum: 1000000
      description: The attempt number the claim gave.

    ClaimRequest:
      type: object
      additionalProperties: false
      required: [worker_id, host, engine_version]
      properties:
        worker_id:
          $ref: '#/components/schemas/WorkerId'
        host:
          type: string
          minLength: 1
          maxLength: 255
        engine_version:
          type: string
          minLength: 1
          maxLength: 100
          description: Must equal the server's engine version (409 otherwise).
        remaining_s:
          type: number
          minimum: 0
          maximum: 1000000000
          description: |
            Seconds the worker has left (a pilot's time budget); only a job that fits is
            handed out (see the claim's description). Absent: any job.
        slurm_job:
          type: string
          pattern: '^[0-9_]{1,100}$'
          description: The pilot's Slurm job, `ARRAYJOB_TASK` or `JOBID`; recorded on the job.
        checkpoints:
          type: boolean
          description: |
            With `remaining_s`: the worker checkpoints and hands on a job it cannot finish,
            so any job is handed out while `remaining_s` ≥ 2 (API.md, "Checkpoints").

    CheckpointInfo:
      type: object
      description: The latest checkpoint of a queued or running job (API.md, "Checkpoints").
      properties:
        url:
          type: string
          example: /api/worker/jobs/12/checkpoint
        bytes:
          type: integer
        step:
          type: integer
          format: int64
        phase:
          type: string
          enum: [growth, relaxation, shear]
        fraction:
          type: number
          nullable: true
        position:
          type: string
          example: 'shear, cycle 3.5 of 20, step 123456'
        attempt:
          type: integer
        worker_id:
          type: string
        engine_version:
          type: string
        created_at:
          type: number

    CheckpointUpload:
      type: object
      additionalProperties: false
      required: [worker_id, attempt, checkpoint]
      properties:
        worker_id:
          $ref: '#/components/schemas/WorkerId'
        attempt:
          type: integer
          minimum: 1
        checkpoint:
          type: string
          format: byte
          description: The checkpoint file (engine/include/dilatancy/checkpoint.hpp) in base64.

    Claim:
      type: object
      required: [job, lease_s, heartbeat_s]
      properties:
        job:
          type: object
          required: [id, attempt, params]
          properties:
            id:
              type: integer
              format: int64
            attempt:
              type: integer
              minimum: 1
            params:
              $ref: '#/components/schemas/EngineParams'
        lease_s:
          type: number
          description: Seconds the claim lasts without a heartbeat.
        heartbeat_s:
          type: number
          description: How often to heartbeat, `lease_s / 3`.
        checkpoint:
          $ref: '#/components/schemas/CheckpointInfo'
      example:
        job:
          id: 12
          attempt: 1
          params: {n: 400, pressure: 0.002, gamma: 0.01, frequency: 0.002, mu: 1, dt: 0.05,
                   transient_cycles: 2, measured_cycles: 3, phi_ini: 0.82, seed: 1, skin: 0.15,
                   samples_per_cycle: 20, growth_steps: 5000, relax_max_steps: 2000000}
        lease_s: 30
        heartbeat_s: 10

    HeartbeatRequest:
      type: object
      additionalProperties: false
      required: [worker_id, attempt]
      properties:
        worker_id:
          $ref: '#/components/schemas/WorkerId'
        attempt:
          $ref: '#/components/schemas/Attempt'
        progress:
          type: object
          description: |
            The engine's progress (must be an object; `progress: null` is 400). Checked and
            kept: `phase` (a string of at most 40 bytes; null is 400 here), `cycle`,
            `cycles_total`, `fraction` and `phi` (each a finite number, or null: treated as
            absent, e.g. phi before growth ends), and `phi_cycles` (an array of at most 200000
            finite numbers, or null: treated as absent). Errors name `progress.KEY`. Any other
            key is accepted and dropped. Absent: the stored progress becomes `{}`.
          properties:
            phase:
              type: string
              maxLength: 40
            cycle:
              type: number
              nullable: true
            cycles_total:
              type: number
              nullable: true
            fraction:
              type: number
              nullable: true
            phi:
              type: number
              nullable: true
            phi_cycles:
              type: array
              nullable: true
              maxItems: 200000
              items:
                type: number
              description: phi at the end of each shear cycle so far (transient, then measured).
          additionalProperties: true

    HeartbeatResponse:
      type: object
      required: [continue]
      properties:
        continue:
          type: boolean
          description: true when the lease was extended; false when the worker should stop.
        reason:
          type: string
          enum: [cancelled, lease lost]
          description: 'Present only with `continue: false`.'

    EngineResult:
      type: object
      additionalProperties: true
      description: |
        The engine's full protocol result JSON (non-finite numbers written as null). The
        server requires only the five summary keys (each a number or null) and stores the rest
        as given.
      required: [delta_phi, delta_phi_err, phi0, storage_modulus, loss_modulus]
      properties:
        kind:
          type: string
          example: protocol
        delta_phi:
          type: number
          nullable: true
        delta_phi_err:
          type: number
          nullable: true
        phi0:
          type: number
          nullable: true
        storage_modulus:
          type: number
          nullable: true
        loss_modulus:
          type: number
          nullable: true
        stroboscopic_msd:
          type: number
          nullable: true
          description: 'the bulk disks'' mean square non-affine displacement between consecutive Omega t = 2 n pi, in d0^2, averaged over the measured cycles (issue 31; docs/model.md "The stroboscopic displacement")'
        irreversible_fraction:
          type: number
          nullable: true
          description: 'the fraction of bulk disks that moved more than 0.01 d0 over a cycle, averaged over the measured cycles'
        stroboscopic_msd_cycles:
          type: array
          items: {type: number, nullable: true}
        irreversible_fraction_cycles:
          type: array
          items: {type: number, nullable: true}
        phi_cycles:
          type: array
          items:
            type: number
            nullable: true
        transient_phi_cycles:
          type: array
          items:
            type: number
            nullable: true
        params:
          $ref: '#/components/schemas/EngineParams'
        l0:
          type: number
          nullable: true
        wall_disks:
          type: integer
        effects: {}
        relaxation:
          type: object
          additionalProperties: true
        series:
          type: object
          additionalProperties: true
        steps:
          type: integer
          format: int64
        wall_time_s:
          type: number
          nullable: true
        engine:
          $ref: '#/components/schemas/EngineInfo'

    ResultProvenance:
      type: object
      description: |
        Where the result was computed. Keys other than these are accepted and ignored. The
        times are finite numbers >= 0 (Unix seconds; `wall_time_s` seconds). `engine.version`
        must equal the server's engine version (409 `field: "provenance.engine.version"`
        otherwise); `engine.git_commit` and `engine.build_type` are strings.
      required: [host, started_at, finished_at, wall_time_s, engine]
      properties:
        host:
          type: string
        started_at:
          type: number
          minimum: 0
        finished_at:
          type: number
          minimum: 0
        wall_time_s:
          type: number
          minimum: 0
        cpu_time_s:
          type: number
          nullable: true
          minimum: 0
          description: Optional; the CPU seconds of the thread that ran the engine.
        engine:
          $ref: '#/components/schemas/EngineInfo'
        slurm_job:
          type: string
          nullable: true
          pattern: '^[0-9_]{1,100}$'
          description: The pilot's Slurm job; kept with the result.

    ResultRequest:
      type: object
      additionalProperties: false
      required: [worker_id, attempt, result, provenance]
      properties:
        worker_id:
          $ref: '#/components/schemas/WorkerId'
        attempt:
          $ref: '#/components/schemas/Attempt'
        result:
          $ref: '#/components/schemas/EngineResult'
        provenance:
          $ref: '#/components/schemas/ResultProvenance'
        snapshot:
          type: object
          nullable: true
          additionalProperties: true
          description: |
            The job's final configuration, as the engine's `dump_json` writes it (the shape of
            `Snapshot`; the server checks only that it is an object, 400 `field: "snapshot"`
            otherwise). Stored with the result and served by `GET /api/jobs/{id}/snapshot`;
            null or absent: no snapshot.

    ResultStored:
      type: object
      required: [stored, duplicate]
      properties:
        stored:
          type: boolean
          enum: [true]
        duplicate:
          type: boolean
          description: The identity already had a stored result (kept; this one is dropped).

    EngineError:
      type: object
      additionalProperties: true
      description: |
        The engine's error JSON. Its `error` string becomes the job's error message; without
        one, the whole object as JSON text does.
      properties:
        error:
          type: string
        kind:
          type: string
          enum: [invalid_parameter, unstable, cancelled, error]
        field:
          type: string
          nullable: true
          description: 'With `kind: invalid_parameter`.'
        step:
          type: integer
          format: int64
          description: 'With `kind: unstable`.'

    FailureRequest:
      type: object
      additionalProperties: false
      required: [worker_id, attempt, error, retryable]
      properties:
        worker_id:
          $ref: '#/components/schemas/WorkerId'
        attempt:
          $ref: '#/components/schemas/Attempt'
        error:
          $ref: '#/components/schemas/EngineError'
        retryable:
          type: boolean
          description: false fails the job at once; true requeues it while attempts are left.

    FailureRecorded:
      type: object
      required: [ignored]
      properties:
        ignored:
          type: boolean
          description: true when the attempt was no longer current and nothing changed.

    ReleaseRequest:
      type: object
      additionalProperties: false
      required: [worker_id, attempt]
      properties:
        worker_id:
          $ref: '#/components/schemas/WorkerId'
        attempt:
          $ref: '#/components/schemas/Attempt'

    Released:
      type: object
      required: [released]
      properties:
        released:
          type: boolean
          description: false when the attempt was no longer current and nothing changed.
