import datetime
from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.decision_status import DecisionStatus
from ...models.list_sessions_include import ListSessionsInclude
from ...models.list_sessions_order import ListSessionsOrder
from ...models.problem import Problem
from ...models.session_list import SessionList
from ...types import UNSET, Response, Unset


def _get_kwargs(
    *,
    framework: str | Unset = UNSET,
    framework_revision: int | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    updated_after: datetime.datetime | Unset = UNSET,
    updated_before: datetime.datetime | Unset = UNSET,
    order: ListSessionsOrder | Unset = UNSET,
    include: ListSessionsInclude | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> dict[str, Any]:

    params: dict[str, Any] = {}

    params["framework"] = framework

    params["framework_revision"] = framework_revision

    json_label: list[str] | Unset = UNSET
    if not isinstance(label, Unset):
        json_label = label

    params["label"] = json_label

    json_status: str | Unset = UNSET
    if not isinstance(status, Unset):
        json_status = status.value

    params["status"] = json_status

    params["selected"] = selected

    json_updated_after: str | Unset = UNSET
    if not isinstance(updated_after, Unset):
        json_updated_after = updated_after.isoformat()
    params["updated_after"] = json_updated_after

    json_updated_before: str | Unset = UNSET
    if not isinstance(updated_before, Unset):
        json_updated_before = updated_before.isoformat()
    params["updated_before"] = json_updated_before

    json_order: str | Unset = UNSET
    if not isinstance(order, Unset):
        json_order = order.value

    params["order"] = json_order

    json_include: str | Unset = UNSET
    if not isinstance(include, Unset):
        json_include = include.value

    params["include"] = json_include

    params["limit"] = limit

    params["cursor"] = cursor

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/sessions",
        "params": params,
    }

    return _kwargs


def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Problem | SessionList | None:
    if response.status_code == 200:
        response_200 = SessionList.from_dict(response.json())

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


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Problem | SessionList]:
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
    framework_revision: int | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    updated_after: datetime.datetime | Unset = UNSET,
    updated_before: datetime.datetime | Unset = UNSET,
    order: ListSessionsOrder | Unset = UNSET,
    include: ListSessionsInclude | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> Response[Problem | SessionList]:
    """Lists sessions matching every filter given, newest first by creation (or, with
    `order=updated`, by latest change), ties broken by id. Pages are stable while sessions are
    created and changed: a walk with `cursor` sees every session that existed when it started and
    did not change during it exactly once (a session that changes moves to the front of
    `order=updated`, before the cursor).

     With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        framework_revision (int | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        updated_after (datetime.datetime | Unset):
        updated_before (datetime.datetime | Unset):
        order (ListSessionsOrder | Unset): The order of `GET /v1/sessions`, newest first.
        include (ListSessionsInclude | Unset): What `include` adds to each list item.
        limit (int | Unset):
        cursor (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | SessionList]
    """

    kwargs = _get_kwargs(
        framework=framework,
        framework_revision=framework_revision,
        label=label,
        status=status,
        selected=selected,
        updated_after=updated_after,
        updated_before=updated_before,
        order=order,
        include=include,
        limit=limit,
        cursor=cursor,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    framework: str | Unset = UNSET,
    framework_revision: int | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    updated_after: datetime.datetime | Unset = UNSET,
    updated_before: datetime.datetime | Unset = UNSET,
    order: ListSessionsOrder | Unset = UNSET,
    include: ListSessionsInclude | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> Problem | SessionList | None:
    """Lists sessions matching every filter given, newest first by creation (or, with
    `order=updated`, by latest change), ties broken by id. Pages are stable while sessions are
    created and changed: a walk with `cursor` sees every session that existed when it started and
    did not change during it exactly once (a session that changes moves to the front of
    `order=updated`, before the cursor).

     With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        framework_revision (int | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        updated_after (datetime.datetime | Unset):
        updated_before (datetime.datetime | Unset):
        order (ListSessionsOrder | Unset): The order of `GET /v1/sessions`, newest first.
        include (ListSessionsInclude | Unset): What `include` adds to each list item.
        limit (int | Unset):
        cursor (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | SessionList
    """

    return sync_detailed(
        client=client,
        framework=framework,
        framework_revision=framework_revision,
        label=label,
        status=status,
        selected=selected,
        updated_after=updated_after,
        updated_before=updated_before,
        order=order,
        include=include,
        limit=limit,
        cursor=cursor,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    framework: str | Unset = UNSET,
    framework_revision: int | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    updated_after: datetime.datetime | Unset = UNSET,
    updated_before: datetime.datetime | Unset = UNSET,
    order: ListSessionsOrder | Unset = UNSET,
    include: ListSessionsInclude | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> Response[Problem | SessionList]:
    """Lists sessions matching every filter given, newest first by creation (or, with
    `order=updated`, by latest change), ties broken by id. Pages are stable while sessions are
    created and changed: a walk with `cursor` sees every session that existed when it started and
    did not change during it exactly once (a session that changes moves to the front of
    `order=updated`, before the cursor).

     With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        framework_revision (int | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        updated_after (datetime.datetime | Unset):
        updated_before (datetime.datetime | Unset):
        order (ListSessionsOrder | Unset): The order of `GET /v1/sessions`, newest first.
        include (ListSessionsInclude | Unset): What `include` adds to each list item.
        limit (int | Unset):
        cursor (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Problem | SessionList]
    """

    kwargs = _get_kwargs(
        framework=framework,
        framework_revision=framework_revision,
        label=label,
        status=status,
        selected=selected,
        updated_after=updated_after,
        updated_before=updated_before,
        order=order,
        include=include,
        limit=limit,
        cursor=cursor,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    framework: str | Unset = UNSET,
    framework_revision: int | Unset = UNSET,
    label: list[str] | Unset = UNSET,
    status: DecisionStatus | Unset = UNSET,
    selected: str | Unset = UNSET,
    updated_after: datetime.datetime | Unset = UNSET,
    updated_before: datetime.datetime | Unset = UNSET,
    order: ListSessionsOrder | Unset = UNSET,
    include: ListSessionsInclude | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> Problem | SessionList | None:
    """Lists sessions matching every filter given, newest first by creation (or, with
    `order=updated`, by latest change), ties broken by id. Pages are stable while sessions are
    created and changed: a walk with `cursor` sees every session that existed when it started and
    did not change during it exactly once (a session that changes moves to the front of
    `order=updated`, before the cursor).

     With API keys on, needs a key of role `clinician` or above.

    Args:
        framework (str | Unset):
        framework_revision (int | Unset):
        label (list[str] | Unset):
        status (DecisionStatus | Unset): Whether MUPCR found a unique maximum.
        selected (str | Unset):
        updated_after (datetime.datetime | Unset):
        updated_before (datetime.datetime | Unset):
        order (ListSessionsOrder | Unset): The order of `GET /v1/sessions`, newest first.
        include (ListSessionsInclude | Unset): What `include` adds to each list item.
        limit (int | Unset):
        cursor (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Problem | SessionList
    """

    return (
        await asyncio_detailed(
            client=client,
            framework=framework,
            framework_revision=framework_revision,
            label=label,
            status=status,
            selected=selected,
            updated_after=updated_after,
            updated_before=updated_before,
            order=order,
            include=include,
            limit=limit,
            cursor=cursor,
        )
    ).parsed
