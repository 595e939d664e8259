from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.decision_status import DecisionStatus
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    *,
    framework: str | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    after_seq: int | Unset = UNSET,
    last_event_id: int | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(last_event_id, Unset):
        headers["Last-Event-ID"] = str(last_event_id)

    params: dict[str, Any] = {}

    params["framework"] = framework

    json_label: list[str] | Unset = UNSET
    if not isinstance(label, Unset):
        json_label = label

    params["label"] = json_label

    json_status: str | Unset = UNSET
    if not isinstance(status, Unset):
        json_status = status.value

    params["status"] = json_status

    params["selected"] = selected

    params["after_seq"] = after_seq

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/stream",
        "params": params,
    }

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Problem | str | None:
    if response.status_code == 200:
        response_200 = response.text
        return response_200

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 422:
        response_422 = Problem.from_dict(response.json())

        return response_422

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 500:
        response_500 = Problem.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Problem.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[Problem | str]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient,
    framework: str | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    after_seq: int | Unset = UNSET,
    last_event_id: int | Unset = UNSET,
) -> Response[Problem | str]:
    """Streams the accepted changes of every session matching the filters (a ward's tablet): one
    SSE event `change` per change set (data: WardEvent) and one `erased` per erasure (data:
    WardErasure), in the order the log took them; each `id` is the entry's number in the whole
    log's sequence, durable across restarts. Reconnect with `Last-Event-ID` to resume exactly after
    the last event received. Comment lines every 15 s keep the connection open. The stream ends
    with `lagged` when the client fell too far behind (reconnect to resume) or `shutdown`.

     **A stream** (Server-Sent Events, `text/event-stream`): the response stays open and sends events as
    they happen, so Swagger UI's *Try it out* shows nothing until the stream ends (it waits for the end
    of the response). Follow it with

    ```
    curl -N -H 'Accept: text/event-stream' -H "Authorization: Bearer $KEY"
    http://localhost:8080/v1/stream?label=room%3D3B
    ```

    (`-N`: print each event as it arrives; leave out `Authorization` on a server without keys), or with
    `EventSource`, or the Python client's `mupqbaf_follow`.

    With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        after_seq (int | Unset):
        last_event_id (int | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | str]
    """

    kwargs = _get_kwargs(
        framework=framework,
        label=label,
        status=status,
        selected=selected,
        after_seq=after_seq,
        last_event_id=last_event_id,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    framework: str | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    after_seq: int | Unset = UNSET,
    last_event_id: int | Unset = UNSET,
) -> Problem | str | None:
    """Streams the accepted changes of every session matching the filters (a ward's tablet): one
    SSE event `change` per change set (data: WardEvent) and one `erased` per erasure (data:
    WardErasure), in the order the log took them; each `id` is the entry's number in the whole
    log's sequence, durable across restarts. Reconnect with `Last-Event-ID` to resume exactly after
    the last event received. Comment lines every 15 s keep the connection open. The stream ends
    with `lagged` when the client fell too far behind (reconnect to resume) or `shutdown`.

     **A stream** (Server-Sent Events, `text/event-stream`): the response stays open and sends events as
    they happen, so Swagger UI's *Try it out* shows nothing until the stream ends (it waits for the end
    of the response). Follow it with

    ```
    curl -N -H 'Accept: text/event-stream' -H "Authorization: Bearer $KEY"
    http://localhost:8080/v1/stream?label=room%3D3B
    ```

    (`-N`: print each event as it arrives; leave out `Authorization` on a server without keys), or with
    `EventSource`, or the Python client's `mupqbaf_follow`.

    With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        after_seq (int | Unset):
        last_event_id (int | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | str
    """

    return sync_detailed(
        client=client,
        framework=framework,
        label=label,
        status=status,
        selected=selected,
        after_seq=after_seq,
        last_event_id=last_event_id,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    framework: str | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    after_seq: int | Unset = UNSET,
    last_event_id: int | Unset = UNSET,
) -> Response[Problem | str]:
    """Streams the accepted changes of every session matching the filters (a ward's tablet): one
    SSE event `change` per change set (data: WardEvent) and one `erased` per erasure (data:
    WardErasure), in the order the log took them; each `id` is the entry's number in the whole
    log's sequence, durable across restarts. Reconnect with `Last-Event-ID` to resume exactly after
    the last event received. Comment lines every 15 s keep the connection open. The stream ends
    with `lagged` when the client fell too far behind (reconnect to resume) or `shutdown`.

     **A stream** (Server-Sent Events, `text/event-stream`): the response stays open and sends events as
    they happen, so Swagger UI's *Try it out* shows nothing until the stream ends (it waits for the end
    of the response). Follow it with

    ```
    curl -N -H 'Accept: text/event-stream' -H "Authorization: Bearer $KEY"
    http://localhost:8080/v1/stream?label=room%3D3B
    ```

    (`-N`: print each event as it arrives; leave out `Authorization` on a server without keys), or with
    `EventSource`, or the Python client's `mupqbaf_follow`.

    With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        after_seq (int | Unset):
        last_event_id (int | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | str]
    """

    kwargs = _get_kwargs(
        framework=framework,
        label=label,
        status=status,
        selected=selected,
        after_seq=after_seq,
        last_event_id=last_event_id,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    framework: str | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    after_seq: int | Unset = UNSET,
    last_event_id: int | Unset = UNSET,
) -> Problem | str | None:
    """Streams the accepted changes of every session matching the filters (a ward's tablet): one
    SSE event `change` per change set (data: WardEvent) and one `erased` per erasure (data:
    WardErasure), in the order the log took them; each `id` is the entry's number in the whole
    log's sequence, durable across restarts. Reconnect with `Last-Event-ID` to resume exactly after
    the last event received. Comment lines every 15 s keep the connection open. The stream ends
    with `lagged` when the client fell too far behind (reconnect to resume) or `shutdown`.

     **A stream** (Server-Sent Events, `text/event-stream`): the response stays open and sends events as
    they happen, so Swagger UI's *Try it out* shows nothing until the stream ends (it waits for the end
    of the response). Follow it with

    ```
    curl -N -H 'Accept: text/event-stream' -H "Authorization: Bearer $KEY"
    http://localhost:8080/v1/stream?label=room%3D3B
    ```

    (`-N`: print each event as it arrives; leave out `Authorization` on a server without keys), or with
    `EventSource`, or the Python client's `mupqbaf_follow`.

    With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        after_seq (int | Unset):
        last_event_id (int | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | str
    """

    return (
        await asyncio_detailed(
            client=client,
            framework=framework,
            label=label,
            status=status,
            selected=selected,
            after_seq=after_seq,
            last_event_id=last_event_id,
        )
    ).parsed
