asyncapi: 3.0.0
info:
  title: rrtformer session stream
  description: |-
    The WebSocket stream of a planning session: `GET /v1/sessions/{id}/stream` (the HTTP routes, including session creation, are in the OpenAPI document `openapi/openapi.json`, served at `/openapi.json`). Messages are JSON text frames.

    **On connect** the server sends one `plan` message with the session's current plan (`reason: null`).

    **Client messages** (`updateRequest`) carry one `update` or a batch of `updates` (applied in order and atomically) and an optional `seq`. Each is answered by exactly one `ack` (applied; `replanned: true` means a `plan` message follows) or `error` (rejected, the session unchanged), echoing the `seq`; its `code` is one of the HTTP API's stable codes. A frame that is not a valid `updateRequest` gets an `error` with `code: INVALID_REQUEST` (with `seq: null` when it is not even JSON of that shape), and so does a binary frame; a message larger than the service's `max_body_bytes` closes the stream with close code 1009 (message too big).

    **Plans** are pushed whenever the session's plan changes, whatever changed it (this client, another stream client, `POST /v1/sessions/{id}/updates`, or the service itself); `reason` says why. Plans coalesce, latest wins: a slow reader receives the newest plan, not every intermediate one, so compare `map_version` rather than counting messages.

    **Keep-alive**: the server sends a WebSocket ping every 20 s; clients answer with a pong (WebSocket libraries do this on their own).

    **End**: the stream closes when the session is deleted or expires (idle TTL; close code 1000), when the client closes it, or when the service shuts down (close code 1001, going away). A `GET` on the route without the WebSocket upgrade headers answers 400 `INVALID_REQUEST` as a problem object. A closed stream does not come back: `GET /v1/sessions/{id}` answers 404 `NOT_FOUND` for a session that is gone; create a new one.

    **Authentication**: when the service runs with API keys, the upgrade request needs `Authorization: Bearer <key>` (401 before the upgrade otherwise) — or, for clients that cannot set headers on a WebSocket handshake (browsers), the key as `?access_token=<key>` in the URL — and a session is only visible to the key that created it (404 for any other).

    **Convention**: this document describes the server (AsyncAPI 3). Client messages are operations the server `receive`s; `ack` and `error` are the `reply` of that operation; `plan` is an operation the server `send`s.
  license:
    name: MIT OR Apache-2.0
  version: 0.1.0
defaultContentType: application/json
servers:
  local:
    description: '`rrtformer serve` with its default address; use `wss` behind a TLS-terminating proxy.'
    host: localhost:8080
    protocol: ws
    security:
    - $ref: '#/components/securitySchemes/api_key'
channels:
  sessionStream:
    title: Session stream
    description: One WebSocket connection to one session.
    address: /v1/sessions/{id}/stream
    bindings:
      ws:
        bindingVersion: 0.1.0
        headers:
          type: object
          properties:
            Authorization:
              description: '`Bearer <key>`; needed only when the service runs with API keys.'
              type: string
            X-Session-Key:
              description: 'Not read by the service: the routing key a sticky ingress hashes on when several replicas run (see docker/README.md, "Sessions behind several replicas").'
              type: string
        method: GET
    messages:
      ack:
        $ref: '#/components/messages/ack'
      error:
        $ref: '#/components/messages/error'
      plan:
        $ref: '#/components/messages/plan'
      updateRequest:
        $ref: '#/components/messages/updateRequest'
    parameters:
      id:
        description: The session id, from `POST /v1/sessions` (`id`).
operations:
  receiveUpdates:
    title: Receive updates
    summary: A client sends map, robot or goal updates; each message is answered by `ack` or `error` with its `seq`.
    action: receive
    channel:
      $ref: '#/channels/sessionStream'
    messages:
    - $ref: '#/channels/sessionStream/messages/updateRequest'
    reply:
      channel:
        $ref: '#/channels/sessionStream'
      messages:
      - $ref: '#/channels/sessionStream/messages/ack'
      - $ref: '#/channels/sessionStream/messages/error'
  sendPlans:
    title: Send plans
    summary: The server sends the current plan on connect and the newest plan whenever it changes (latest wins).
    action: send
    channel:
      $ref: '#/channels/sessionStream'
    messages:
    - $ref: '#/channels/sessionStream/messages/plan'
components:
  messages:
    ack:
      title: '`ack` message'
      name: ack
      summary: An update message was applied.
      contentType: application/json
      correlationId:
        description: The client's `seq`, echoed in the `ack` or `error` that answers it (`null` when it sent none or the frame did not parse).
        location: $message.payload#/seq
      examples:
      - name: applied_and_replanned
        payload:
          type: ack
          map_version: 3
          replanned: true
          seq: 2
      payload:
        description: An update message was applied.
        type: object
        properties:
          type:
            type: string
            enum:
            - ack
          map_version:
            description: The map version after it.
            type: integer
            format: int64
            minimum: 0
          replanned:
            description: Whether the plan changed (a `plan` message follows).
            type: boolean
          seq:
            description: The client's `seq`.
            type:
            - integer
            - 'null'
            format: int64
            minimum: 0
        required:
        - seq
        - map_version
        - replanned
        - type
    error:
      title: '`error` message'
      name: error
      summary: An update message was rejected; the session is unchanged.
      contentType: application/json
      correlationId:
        description: The client's `seq`, echoed in the `ack` or `error` that answers it (`null` when it sent none or the frame did not parse).
        location: $message.payload#/seq
      examples:
      - name: patch_outside_map
        payload:
          type: error
          code: INVALID_UPDATE
          detail: 'updates[0]: patch at [95, 0] of size [10, 1] does not fit inside the map of [100, 100] cells'
          seq: 3
      payload:
        description: An update message was rejected; the session is unchanged.
        type: object
        properties:
          type:
            type: string
            enum:
            - error
          code:
            description: The stable error code (`INVALID_UPDATE`, ...).
            $ref: '#/components/schemas/ErrorCode'
          detail:
            description: What was wrong.
            type: string
          seq:
            description: The client's `seq`.
            type:
            - integer
            - 'null'
            format: int64
            minimum: 0
        required:
        - seq
        - code
        - detail
        - type
    plan:
      title: '`plan` message'
      name: plan
      summary: The plan changed (also sent once when the stream opens).
      contentType: application/json
      payload:
        description: The plan changed (also sent once when the stream opens).
        allOf:
        - description: The plan changed (also sent once when the stream opens).
          $ref: '#/components/schemas/PlanEvent'
        - type: object
          properties:
            type:
              type: string
              enum:
              - plan
          required:
          - type
    updateRequest:
      title: Update request
      name: updateRequest
      summary: 'A message from a stream client: one update or a batch, with an optional client sequence number echoed in the answer.'
      contentType: application/json
      correlationId:
        description: The client's `seq`, echoed in the `ack` or `error` that answers it (`null` when it sent none or the frame did not parse).
        location: $message.payload#/seq
      examples:
      - name: robot_moved
        summary: 'The robot moved: plan from its new position.'
        payload:
          seq: 1
          update:
            type: robot
            position:
            - 4.5
            - 2.5
      - name: door_closed_and_new_goal
        summary: 'A batch, applied atomically: two cells become occupied, and a new goal.'
        payload:
          seq: 2
          updates:
          - type: map_patch
            data:
            - 100
            - 100
            height: 1
            width: 2
            x: 10
            y: 4
          - type: goal
            position:
            - 17.5
            - 12.5
      payload:
        $ref: '#/components/schemas/StreamRequest'
  schemas:
    ErrorCode:
      description: Stable, machine-readable error codes.
      type: string
      enum:
      - INVALID_REQUEST
      - INVALID_MAP
      - MAP_TOO_LARGE
      - BUDGET_EXCEEDED
      - START_OUTSIDE_MAP
      - GOAL_OUTSIDE_MAP
      - START_OCCUPIED
      - GOAL_OCCUPIED
      - FRAME_MISMATCH
      - INVALID_PARAMETER
      - UNKNOWN_PLANNER
      - UNSUPPORTED_MEDIA_TYPE
      - PAYLOAD_TOO_LARGE
      - NOT_FOUND
      - METHOD_NOT_ALLOWED
      - OVERLOADED
      - UNAUTHORIZED
      - MODEL_UNAVAILABLE
      - INVALID_UPDATE
      - TOO_MANY_SESSIONS
      - RATE_LIMITED
      - MAP_NOT_FOUND
      - MAP_CHANGED
      - PRECONDITION_FAILED
      - INTERNAL
    Header:
      description: '`std_msgs/Header`.'
      type: object
      additionalProperties: false
      properties:
        frame_id:
          description: 'The pose''s frame: the map''s frame, or empty for "the map''s".'
          type: string
          example: map
        stamp:
          description: Accepted and ignored (`builtin_interfaces/Time`).
          type: object
    ModelRef:
      description: 'Which learned model ran: compare the digests with `models/manifest.json`.'
      type: object
      properties:
        name:
          description: Model name (`rrtformer2d`, `rrtformer3d`).
          type: string
          example: rrtformer2d
        encoder_sha256:
          description: First 12 hex digits of the encoder graph's sha256.
          type: string
          example: b34879be2bfd
        sha256:
          description: First 12 hex digits of the sampler graph's sha256.
          type: string
          example: 70571c54cafe
      required:
      - name
      - sha256
      - encoder_sha256
    NamedObstacle:
      description: |-
        A shape with an id, as sent in an `obstacles` update's `add`. Exactly
        one of the shape fields is given, matching the map's dimension.
      type: object
      additionalProperties: false
      properties:
        box:
          description: '3D `[x, y, z, w, h, d]`: lower corner and extents.'
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
        circle:
          description: 2D `[x, y, r]`.
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
        id:
          description: Unique within the session.
          type: string
          example: box-7
        rectangle:
          description: '2D `[x, y, w, h]`: lower-left corner, width, height.'
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
        sphere:
          description: 3D `[x, y, z, r]`.
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
      required:
      - id
    NavPath:
      description: '`nav_msgs/Path`.'
      type: object
      additionalProperties: false
      properties:
        header:
          description: The map's frame and the time the plan was made.
          $ref: '#/components/schemas/Header'
        poses:
          description: Start first, goal last, about one map cell apart.
          type: array
          items:
            $ref: '#/components/schemas/PoseStamped'
      required:
      - header
      - poses
    PlanEvent:
      description: 'A `plan` message: the plan for `map_version`, and why it changed.'
      type: object
      properties:
        map_version:
          description: The map version the plan is valid on.
          type: integer
          format: int64
          minimum: 0
        plan:
          description: The plan.
          $ref: '#/components/schemas/PlanResponse'
        reason:
          oneOf:
          - type: 'null'
          - description: Why it changed (`null` for the plan sent when a stream opens).
            $ref: '#/components/schemas/ReplanReason'
      required:
      - map_version
      - reason
      - plan
    PlanResponse:
      description: '`POST /v1/plan` response and `rrtformer plan` output.'
      type: object
      properties:
        cost:
          description: |-
            The path's cost under the request's objective: its length (world
            units), plus `cost_weight` × ∫ c ds on maps with cell costs;
            recomputed by the independent validator. `null` when there is no
            path.
          type:
          - number
          - 'null'
          format: double
        length:
          description: |-
            Geometric length of `path`, world units (`cost` without the cell
            costs). Absent when there is no path.
          type:
          - number
          - 'null'
          format: double
        max_cell_cost:
          description: |-
            Highest cell cost the path runs through, as a fraction of the worst
            free cell (0 free … 1 = Nav2 cost 252 / ROS value 98–99). Absent
            when there is no path.
          type:
          - number
          - 'null'
          format: double
        mean_cell_cost:
          description: |-
            Length-weighted mean cell cost along the path, same scale. Absent
            when there is no path.
          type:
          - number
          - 'null'
          format: double
        model:
          oneOf:
          - type: 'null'
          - description: The learned model that guided sampling (`rrt_star_former` only).
            $ref: '#/components/schemas/ModelRef'
        nav2_error_code:
          description: |-
            `status` as a `nav2_msgs/action/ComputePathToPose` result code: 0
            `NONE`, 207 `TIMEOUT`, 208 `NO_VALID_PATH`.
          type: integer
          example: 0
          format: int32
          minimum: 0
        path:
          description: Waypoints in world coordinates, start first, goal last.
          type: array
          items:
            type: array
            items:
              type: number
              format: double
        planner:
          description: The planner that ran.
          type: string
        ros_path:
          oneOf:
          - type: 'null'
          - description: |-
              `path` as a ROS `nav_msgs/Path`, when the request asked for
              `"output": "nav_msgs/Path"`.
            $ref: '#/components/schemas/NavPath'
        seed:
          description: The seed used (echoed when it was chosen at random).
          type: integer
          format: int64
          minimum: 0
        stats:
          description: Run statistics.
          $ref: '#/components/schemas/ResponseStats'
        status:
          description: Solved or not, and why not.
          $ref: '#/components/schemas/PlanStatus'
        tree:
          description: |-
            The planner's final tree, when the request asked for it with
            `include_tree`: one `[parent, child]` pair of world points per edge.
          type:
          - array
          - 'null'
          items:
            type: array
            items:
              type: array
              items:
                type: number
                format: double
      required:
      - status
      - nav2_error_code
      - path
      - cost
      - planner
      - seed
      - stats
    PlanStatus:
      description: |-
        Whether a path was found, and if not, why (the distinctions Nav2's
        `ComputePathToPose` makes; see `nav2_error_code`).
      type: string
      enum:
      - solved
      - no_valid_path
      - timeout
      - no_path
    Point3:
      description: '`geometry_msgs/Point`.'
      type: object
      additionalProperties: false
      properties:
        x:
          description: x, world units.
          type: number
          format: double
        y:
          description: y, world units.
          type: number
          format: double
        z:
          description: z, world units (ignored on 2D maps). Default 0.
          type: number
          format: double
      required:
      - x
      - y
    Pose:
      description: '`geometry_msgs/Pose`.'
      type: object
      additionalProperties: false
      properties:
        orientation:
          oneOf:
          - type: 'null'
          - description: |-
              `geometry_msgs/Quaternion`; the goal's heading in a `nav_msgs/Path`
              answer. Default: the identity.
            $ref: '#/components/schemas/Quaternion'
        position:
          description: '`geometry_msgs/Point`.'
          $ref: '#/components/schemas/Point3'
      required:
      - position
    PoseStamped:
      description: '`geometry_msgs/PoseStamped`.'
      type: object
      additionalProperties: false
      properties:
        header:
          oneOf:
          - type: 'null'
          - description: '`std_msgs/Header`: only `frame_id` is read.'
            $ref: '#/components/schemas/Header'
        pose:
          description: The pose.
          $ref: '#/components/schemas/Pose'
      required:
      - pose
    Quaternion:
      description: '`geometry_msgs/Quaternion`.'
      type: object
      additionalProperties: false
      properties:
        w:
          description: w.
          type: number
          format: double
        x:
          description: x.
          type: number
          format: double
        y:
          description: y.
          type: number
          format: double
        z:
          description: z.
          type: number
          format: double
      required:
      - x
      - y
      - z
      - w
    ReplanReason:
      description: Why a plan changed.
      type: string
      enum:
      - blocked
      - robot_moved
      - goal_changed
      - improved
      - cost_increased
    ResponseStats:
      description: Statistics of a run (times in milliseconds, costs in world units).
      type: object
      properties:
        collision_checks:
          description: State and motion checks.
          type: integer
          format: int64
          minimum: 0
        cost_history:
          description: '`[t_ms, cost]` at every improvement; costs never increase.'
          type: array
          items:
            type: array
            items:
              type: number
              format: double
        encoder_cache_hit:
          description: '`rrt_star_former`: the map''s encoder features came from the cache.'
          type:
          - boolean
          - 'null'
        encoder_time_ms:
          description: |-
            `rrt_star_former`: time in the encoder (0 when the map's features
            were cached). With concurrent inference (`inference_lag` > 0) the
            encoder runs on the inference thread while the planner samples
            uniformly, like `inference_time_ms`, and is counted once its first
            prediction is used (0 when the plan ended before); with
            `inference_lag: 0` it runs on the planner's thread, inside
            `planning_time_ms` and `time_to_first_solution_ms`.
          type:
          - number
          - 'null'
          format: double
        engaged_at_iteration:
          description: |-
            `rrt_star_former`: the iteration at which the model engaged (see
            `params.engage_after`); absent when the query was solved (or the
            budget ran out) before it did, so no model work was done.
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
        final_cost:
          description: Best cost at the end, before smoothing.
          type:
          - number
          - 'null'
          format: double
        guided_samples:
          description: |-
            `rrt_star_former`: draws down the cost-to-go guide while a model
            prediction was on its way (see `params.guided_draws`); neither
            learned nor uniform.
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
        inference_calls:
          description: |-
            `rrt_star_former`: sampler-graph runs (one prediction serves many
            draws until the branch it conditions on changes).
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
        inference_time_ms:
          description: |-
            `rrt_star_former`: time in the sampler graph. The graph runs on an
            inference thread beside the planner (see `inference_wait_ms`), so
            this is CPU time off the planner's path, not part of
            `planning_time_ms`.
          type:
          - number
          - 'null'
          format: double
        inference_wait_ms:
          description: |-
            `rrt_star_former`: time the planner waited for the inference thread
            (part of `planning_time_ms`).
          type:
          - number
          - 'null'
          format: double
        initial_cost:
          description: Cost of the first solution.
          type:
          - number
          - 'null'
          format: double
        iterations:
          description: Sampler calls.
          type: integer
          format: int64
          minimum: 0
        iterations_to_first_solution:
          description: Sampler calls until the first solution.
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
        learned_samples:
          description: '`rrt_star_former`: samples drawn from a predicted mixture.'
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
        model_stalls:
          description: |-
            `rrt_star_former`: times the model was paused for making no progress
            toward the goal (its draws then go uniform for a while).
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
        nodes:
          description: Tree nodes at the end (root included).
          type: integer
          minimum: 0
        nodes_at_first_solution:
          description: Tree size (root included) at the first solution.
          type:
          - integer
          - 'null'
          minimum: 0
        planning_time_ms:
          description: Planning wall time (map parsing excluded).
          type: number
          format: double
        reused_nodes:
          description: |-
            Session re-plans: nodes of the previous tree kept by the repair and
            grown further (absent for a plan from scratch).
          type:
          - integer
          - 'null'
          minimum: 0
        smoothed_cost:
          description: 'Cost after smoothing (only with `smooth: true`).'
          type:
          - number
          - 'null'
          format: double
        stop_reason:
          description: |-
            Why planning stopped (`time_budget`, `max_iterations`, `max_nodes`,
            `first_solution`, `cost_threshold`, `cancelled`).
          type: string
        time_to_first_solution_ms:
          description: Wall time from the start of planning to the first solution.
          type:
          - number
          - 'null'
          format: double
        uniform_samples:
          description: |-
            `rrt_star_former`: uniform samples (the α coin). Goal-biased samples
            are neither learned nor uniform.
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
      required:
      - time_to_first_solution_ms
      - iterations_to_first_solution
      - nodes_at_first_solution
      - initial_cost
      - final_cost
      - planning_time_ms
      - iterations
      - nodes
      - collision_checks
      - cost_history
      - stop_reason
    StreamMessage:
      description: A message from the server on a stream.
      oneOf:
      - description: The plan changed (also sent once when the stream opens).
        allOf:
        - description: The plan changed (also sent once when the stream opens).
          $ref: '#/components/schemas/PlanEvent'
        - type: object
          properties:
            type:
              type: string
              enum:
              - plan
          required:
          - type
      - description: An update message was applied.
        type: object
        properties:
          type:
            type: string
            enum:
            - ack
          map_version:
            description: The map version after it.
            type: integer
            format: int64
            minimum: 0
          replanned:
            description: Whether the plan changed (a `plan` message follows).
            type: boolean
          seq:
            description: The client's `seq`.
            type:
            - integer
            - 'null'
            format: int64
            minimum: 0
        required:
        - seq
        - map_version
        - replanned
        - type
      - description: An update message was rejected; the session is unchanged.
        type: object
        properties:
          type:
            type: string
            enum:
            - error
          code:
            description: The stable error code (`INVALID_UPDATE`, ...).
            $ref: '#/components/schemas/ErrorCode'
          detail:
            description: What was wrong.
            type: string
          seq:
            description: The client's `seq`.
            type:
            - integer
            - 'null'
            format: int64
            minimum: 0
        required:
        - seq
        - code
        - detail
        - type
    StreamRequest:
      description: |-
        A message from a stream client: one update or a batch, with an optional
        client sequence number echoed in the answer.
      type: object
      additionalProperties: false
      properties:
        seq:
          description: Echoed in the `ack` or `error`.
          type:
          - integer
          - 'null'
          format: int64
          minimum: 0
        update:
          oneOf:
          - type: 'null'
          - description: One update.
            $ref: '#/components/schemas/Update'
        updates:
          description: Several updates, applied in order and atomically.
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/Update'
    Update:
      description: |-
        One incremental change, as sent to `POST /v1/sessions/{id}/updates` or
        over the stream.
      oneOf:
      - description: |-
          Cells replaced in a rectangle (box in 3D), with ROS
          `map_msgs/OccupancyGridUpdate` semantics: `x`, `y` (`z`) is the
          lower corner in cells, `data` the new ROS values (−1, 0–100),
          row-major with x fastest; the map's value rules and robot-radius
          inflation apply as for the initial map. Not for sessions created
          from an `obstacles` map (use `obstacles`).
        type: object
        properties:
          type:
            type: string
            enum:
            - map_patch
          data:
            description: '`width × height (× depth)` ROS values.'
            type: array
            items:
              type: integer
              format: int32
          depth:
            description: Layers (3D maps only).
            type:
            - integer
            - 'null'
            minimum: 0
          height:
            description: Rows.
            type: integer
            minimum: 0
          width:
            description: Columns.
            type: integer
            minimum: 0
          x:
            description: First cell column.
            type: integer
            minimum: 0
          y:
            description: First cell row.
            type: integer
            minimum: 0
          z:
            description: First cell layer (3D maps only).
            type:
            - integer
            - 'null'
            minimum: 0
        required:
        - x
        - y
        - width
        - height
        - data
        - type
      - description: |-
          Shapes removed and added, for sessions created from an `obstacles`
          map. `remove` is applied first, so moving an obstacle is a remove
          and an add of the same id. The create request's shapes have the ids
          `circles/0`, `rectangles/1`, `spheres/0`, `boxes/2`, … .
        type: object
        properties:
          type:
            type: string
            enum:
            - obstacles
          add:
            description: Shapes to add, each with a new id.
            type: array
            items:
              $ref: '#/components/schemas/NamedObstacle'
          remove:
            description: Ids to remove.
            type: array
            items:
              type: string
        required:
        - type
      - description: 'The robot''s current position (world coordinates): plan from there.'
        type: object
        properties:
          type:
            type: string
            enum:
            - robot
          position:
            description: Position, 2 or 3 numbers.
            type: array
            items:
              type: number
              format: double
        required:
        - position
        - type
      - description: A new goal (world coordinates).
        type: object
        properties:
          type:
            type: string
            enum:
            - goal
          position:
            description: Position, 2 or 3 numbers.
            type: array
            items:
              type: number
              format: double
        required:
        - position
        - type
  securitySchemes:
    api_key:
      description: An API key as a bearer token on the upgrade request. Only checked when the service is configured with `api_keys` (or `RRTFORMER_API_KEYS`); auth is off by default.
      type: http
      scheme: bearer
