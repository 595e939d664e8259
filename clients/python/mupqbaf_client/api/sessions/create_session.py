from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.create_session import CreateSession
from ...models.problem import Problem
from ...models.session_view import SessionView
from ...types import UNSET, Response, Unset


def _get_kwargs(
    *,
    body: CreateSession,
    idempotency_key: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(idempotency_key, Unset):
        headers["Idempotency-Key"] = idempotency_key

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/sessions",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Problem | SessionView | None:
    if response.status_code == 201:
        response_201 = SessionView.from_dict(response.json())

        return response_201

    if response.status_code == 400:
        response_400 = Problem.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 409:
        response_409 = Problem.from_dict(response.json())

        return response_409

    if response.status_code == 413:
        response_413 = Problem.from_dict(response.json())

        return response_413

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 415:
        response_415 = Problem.from_dict(response.json())

        return response_415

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


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Problem | SessionView]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient,
    body: CreateSession,
    idempotency_key: str | Unset = UNSET,
) -> Response[Problem | SessionView]:
    """Starts a session of a framework: the body is validated like a change set applied to the
    template's initial state (nothing active, everyone indifferent) and recorded as version 1.
    With `Idempotency-Key`, a retry answers the session the first request created.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateSession): Body of `POST /v1/sessions`. Example: {'active': ['CG4', 'CG5',
            'CR3'], 'actor': 'tablet', 'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | SessionView]
    """

    kwargs = _get_kwargs(
        body=body,
        idempotency_key=idempotency_key,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    body: CreateSession,
    idempotency_key: str | Unset = UNSET,
) -> Problem | SessionView | None:
    """Starts a session of a framework: the body is validated like a change set applied to the
    template's initial state (nothing active, everyone indifferent) and recorded as version 1.
    With `Idempotency-Key`, a retry answers the session the first request created.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateSession): Body of `POST /v1/sessions`. Example: {'active': ['CG4', 'CG5',
            'CR3'], 'actor': 'tablet', 'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | SessionView
    """

    return sync_detailed(
        client=client,
        body=body,
        idempotency_key=idempotency_key,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    body: CreateSession,
    idempotency_key: str | Unset = UNSET,
) -> Response[Problem | SessionView]:
    """Starts a session of a framework: the body is validated like a change set applied to the
    template's initial state (nothing active, everyone indifferent) and recorded as version 1.
    With `Idempotency-Key`, a retry answers the session the first request created.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateSession): Body of `POST /v1/sessions`. Example: {'active': ['CG4', 'CG5',
            'CR3'], 'actor': 'tablet', 'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | SessionView]
    """

    kwargs = _get_kwargs(
        body=body,
        idempotency_key=idempotency_key,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    body: CreateSession,
    idempotency_key: str | Unset = UNSET,
) -> Problem | SessionView | None:
    """Starts a session of a framework: the body is validated like a change set applied to the
    template's initial state (nothing active, everyone indifferent) and recorded as version 1.
    With `Idempotency-Key`, a retry answers the session the first request created.

     With API keys on, needs a key of role `robot` or above.

    Args:
        idempotency_key (str | Unset):
        body (CreateSession): Body of `POST /v1/sessions`. Example: {'active': ['CG4', 'CG5',
            'CR3'], 'actor': 'tablet', 'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | SessionView
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
            idempotency_key=idempotency_key,
        )
    ).parsed
