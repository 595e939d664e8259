from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.problem import Problem
from ...types import Response


def _get_kwargs() -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/metrics",
    }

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

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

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
) -> Response[Problem | str]:
    """Prometheus metrics: `mupqbaf_http_requests_total`, `mupqbaf_http_request_duration_seconds`
    (by method and route pattern), `mupqbaf_decisions_total` (by outcome), the heavy-work queue
    (`mupqbaf_heavy_work_admitted`, `mupqbaf_heavy_work_completed_total`,
    `mupqbaf_heavy_work_refused_total`, `mupqbaf_work_stopped_total`), and the connections:
    `mupqbaf_http_connections_open`, `mupqbaf_http_connections_total`,
    `mupqbaf_http_connections_refused_total` (by reason), `mupqbaf_http_connection_timeouts_total`
    (by kind).

     With API keys on, needs a key of role `admin` or above.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | str]
    """

    kwargs = _get_kwargs()

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
) -> Problem | str | None:
    """Prometheus metrics: `mupqbaf_http_requests_total`, `mupqbaf_http_request_duration_seconds`
    (by method and route pattern), `mupqbaf_decisions_total` (by outcome), the heavy-work queue
    (`mupqbaf_heavy_work_admitted`, `mupqbaf_heavy_work_completed_total`,
    `mupqbaf_heavy_work_refused_total`, `mupqbaf_work_stopped_total`), and the connections:
    `mupqbaf_http_connections_open`, `mupqbaf_http_connections_total`,
    `mupqbaf_http_connections_refused_total` (by reason), `mupqbaf_http_connection_timeouts_total`
    (by kind).

     With API keys on, needs a key of role `admin` or above.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | str
    """

    return sync_detailed(
        client=client,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
) -> Response[Problem | str]:
    """Prometheus metrics: `mupqbaf_http_requests_total`, `mupqbaf_http_request_duration_seconds`
    (by method and route pattern), `mupqbaf_decisions_total` (by outcome), the heavy-work queue
    (`mupqbaf_heavy_work_admitted`, `mupqbaf_heavy_work_completed_total`,
    `mupqbaf_heavy_work_refused_total`, `mupqbaf_work_stopped_total`), and the connections:
    `mupqbaf_http_connections_open`, `mupqbaf_http_connections_total`,
    `mupqbaf_http_connections_refused_total` (by reason), `mupqbaf_http_connection_timeouts_total`
    (by kind).

     With API keys on, needs a key of role `admin` or above.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | str]
    """

    kwargs = _get_kwargs()

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
) -> Problem | str | None:
    """Prometheus metrics: `mupqbaf_http_requests_total`, `mupqbaf_http_request_duration_seconds`
    (by method and route pattern), `mupqbaf_decisions_total` (by outcome), the heavy-work queue
    (`mupqbaf_heavy_work_admitted`, `mupqbaf_heavy_work_completed_total`,
    `mupqbaf_heavy_work_refused_total`, `mupqbaf_work_stopped_total`), and the connections:
    `mupqbaf_http_connections_open`, `mupqbaf_http_connections_total`,
    `mupqbaf_http_connections_refused_total` (by reason), `mupqbaf_http_connection_timeouts_total`
    (by kind).

     With API keys on, needs a key of role `admin` or above.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | str
    """

    return (
        await asyncio_detailed(
            client=client,
        )
    ).parsed
